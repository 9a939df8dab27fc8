// A tiny static server for the demo: serves the repository's www/, pkg/ and examples/ (and the browser-test
// fixtures) with correct MIME types (application/wasm, text/javascript). No dependencies.
//   node scripts/serve.mjs [--port 8080]        (or PORT=8080; HOST=0.0.0.0 to listen on every interface)
// Only GET and HEAD are answered (405 otherwise). A request path is percent-decoded (400 if it is
// malformed), resolved against the repository and normalised first; then the file, with its symlinks
// resolved, must lie inside one of the served folders (their own symlinks resolved too), else 404/403.
import { createServer } from 'node:http';
import { readFile, realpath, stat } from 'node:fs/promises';
import { extname, join, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

export const ROOT = resolve(fileURLToPath(new URL('..', import.meta.url)));
const MIME = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.json': 'application/json; charset=utf-8', '.wasm': 'application/wasm',
  '.svg': 'image/svg+xml', '.png': 'image/png', '.ts': 'text/plain; charset=utf-8', '.md': 'text/markdown; charset=utf-8',
};
/** The served folders, relative to the root. */
export const SERVED = ['www', 'pkg', 'examples', join('tests', 'browser', 'fixtures')];

/** A port from text: an integer in 0..65535 (0: any free port); throws a one-line Error otherwise. */
export function parsePort(text, what = '--port') {
  const s = String(text ?? '').trim();
  const n = /^\d{1,5}$/.test(s) ? Number(s) : NaN;
  if (!(n >= 0 && n <= 65535)) throw new Error(`${what} must be an integer in 0..65535 (got ${JSON.stringify(text ?? null)})`);
  return n;
}

const inside = (file, dir) => file === dir || file.startsWith(dir + sep);

/**
 * Maps a request target (`req.url`) to a file under `root`: `{status}` for an answer without a file
 * (400 malformed, 404 outside the served folders, 302 with `location`), or `{file, dirs, ...}` (not
 * yet checked for symlinks or existence).
 */
export function route(target, root = ROOT) {
  let url, path;
  try {
    url = new URL(target, 'http://localhost');
    path = decodeURIComponent(url.pathname);
  } catch {
    return { status: 400, body: 'malformed URL' };
  }
  if (path.includes('\0')) return { status: 400, body: 'malformed URL' };
  if (path === '/' || path === '/index.html') return { status: 302, location: '/www/' + url.search + url.hash };
  if (path === '/embed.html') return { status: 302, location: '/www/embed.html' + url.search };
  // resolve() normalises "." and ".." (also those that came from %2f) before anything is checked
  let file = resolve(root, '.' + path);
  const dirs = SERVED.map((d) => join(root, d));
  if (!dirs.some((d) => inside(file, d))) return { status: 404, body: 'not found' };
  const slash = path.endsWith('/');
  if (slash) file = join(file, 'index.html');
  return { file, dirs, slash, pathname: url.pathname, search: url.search };
}

async function realDirs(dirs) {
  const out = [];
  for (const d of dirs) {
    try { out.push(await realpath(d)); } catch { /* a folder that does not exist serves nothing */ }
  }
  return out;
}

export function serve({ port = 8080, host = '127.0.0.1', root = ROOT, quiet = false } = {}) {
  port = parsePort(port);
  root = resolve(root);
  const server = createServer(async (req, res) => {
    const answer = (status, body = '', headers = {}) => {
      res.writeHead(status, { 'content-type': 'text/plain; charset=utf-8', ...headers });
      res.end(req.method === 'HEAD' ? undefined : body);
    };
    try {
      if (req.method !== 'GET' && req.method !== 'HEAD') return answer(405, 'method not allowed', { allow: 'GET, HEAD' });
      const r = route(req.url, root);
      if (r.status === 302) { res.writeHead(302, { location: r.location }); return res.end(); }
      if (r.status) return answer(r.status, r.body);
      let file = r.file;
      let st = await stat(file).catch(() => null);
      if (st?.isDirectory()) {
        // a folder without its trailing slash: redirect, so that relative links resolve inside it
        if (!r.slash) { res.writeHead(302, { location: r.pathname + '/' + r.search }); return res.end(); }
        file = join(file, 'index.html');
        st = await stat(file).catch(() => null);
      }
      if (!st || !st.isFile()) return answer(404, 'not found');
      // symlinks: the real file must lie inside the real served folders
      const real = await realpath(file);
      if (!(await realDirs(r.dirs)).some((d) => inside(real, d))) return answer(403, 'forbidden');
      const body = await readFile(real);
      res.writeHead(200, { 'content-type': MIME[extname(file)] ?? 'application/octet-stream', 'content-length': body.length, 'cache-control': 'no-cache' });
      res.end(req.method === 'HEAD' ? undefined : body);
    } catch {
      if (!res.headersSent) answer(500, 'internal error');
      else res.destroy();
    }
  });
  return new Promise((ok, fail) => {
    server.once('error', (e) => fail(new Error(`cannot listen on ${host}:${port}: ${e.code ?? e.message}`)));
    server.listen(port, host, () => {
      const addr = server.address();
      server.url = `http://${host === '0.0.0.0' ? 'localhost' : host}:${addr.port}`;
      if (!quiet) console.log(`chemoswim demo: ${server.url}/www/  (embed: ${server.url}/www/embed.html?scene=S1)`);
      ok(server);
    });
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  try {
    const i = process.argv.indexOf('--port');
    const port = i > 0 ? parsePort(process.argv[i + 1]) : parsePort(process.env.PORT ?? '8080', 'PORT');
    await serve({ port, host: process.env.HOST ?? '127.0.0.1' });
  } catch (e) {
    console.error(`serve.mjs: ${e.message}`);
    process.exit(2);
  }
}
