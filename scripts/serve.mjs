// A tiny static server for the demo: serves the repository's www/, pkg/ and examples/ (and the browser-test
// fixtures) with correct MIME types (application/wasm, text/javascript). No dependencies.
//   node scripts/serve.mjs [--port 8080]
import { createServer } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

export const ROOT = resolve(fileURLToPath(new URL('..', import.meta.url)));
const MIME = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.json': 'application/json; charset=utf-8', '.wasm': 'application/wasm',
  '.svg': 'image/svg+xml', '.png': 'image/png', '.ts': 'text/plain; charset=utf-8', '.md': 'text/markdown; charset=utf-8',
};
const ALLOWED = ['/www/', '/pkg/', '/examples/', '/tests/browser/fixtures/'];

export function serve({ port = 8080, host = '127.0.0.1', root = ROOT, quiet = false } = {}) {
  const server = createServer(async (req, res) => {
    try {
      const url = new URL(req.url, 'http://x');
      let path = decodeURIComponent(url.pathname);
      if (path === '/' || path === '/index.html') { res.writeHead(302, { location: '/www/' + url.search + url.hash }); return res.end(); }
      if (path === '/embed.html') { res.writeHead(302, { location: '/www/embed.html' + url.search }); return res.end(); }
      if (!ALLOWED.some((p) => path.startsWith(p) || path + '/' === p)) { res.writeHead(404); return res.end('not found'); }
      if (path.endsWith('/')) path += 'index.html';
      const file = normalize(join(root, path));
      if (!file.startsWith(root + sep)) { res.writeHead(403); return res.end(); }
      const st = await stat(file).catch(() => null);
      if (!st || !st.isFile()) { res.writeHead(404); return res.end('not found'); }
      const body = await readFile(file);
      res.writeHead(200, { 'content-type': MIME[extname(file)] ?? 'application/octet-stream', 'content-length': body.length, 'cache-control': 'no-cache' });
      res.end(req.method === 'HEAD' ? undefined : body);
    } catch (e) {
      res.writeHead(500); res.end(String(e));
    }
  });
  return new Promise((ok, fail) => {
    server.once('error', fail);
    server.listen(port, host, () => {
      const addr = server.address();
      server.url = `http://${host === '0.0.0.0' ? 'localhost' : host}:${addr.port}`;
      if (!quiet) console.log(`chemoswim demo: ${server.url}/www/  (embed: ${server.url}/www/embed.html?scene=S1)`);
      ok(server);
    });
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const i = process.argv.indexOf('--port');
  serve({ port: i > 0 ? +process.argv[i + 1] : +(process.env.PORT ?? 8080), host: process.env.HOST ?? '127.0.0.1' });
}
