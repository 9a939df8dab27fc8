// The demo server (scripts/serve.mjs) serves only www/, pkg/ and the browser-test fixtures: encoded
// slashes, dot segments and symlinks cannot reach anything else; malformed URLs, other methods and a
// bad port get clear answers.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { request } from 'node:http';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, writeFileSync, symlinkSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { serve, parsePort, ROOT } from '../../scripts/serve.mjs';

// a raw request: the path is sent exactly as written (no client-side normalisation of "..")
function get(base, path, method = 'GET') {
  return new Promise((ok, fail) => {
    const u = new URL(base);
    const req = request({ host: u.hostname, port: u.port, path, method }, (res) => {
      let body = '';
      res.setEncoding('utf8');
      res.on('data', (c) => { body += c; });
      res.on('end', () => ok({ status: res.statusCode, headers: res.headers, body }));
    });
    req.on('error', fail);
    req.end();
  });
}

let repo, tree, dir;
before(async () => {
  repo = await serve({ port: 0, quiet: true });
  // a tree of its own: www/ with a symlink out of it, pkg/ that is a symlink to a folder elsewhere
  dir = mkdtempSync(join(tmpdir(), 'chemoswim-serve-'));
  mkdirSync(join(dir, 'root', 'www', 'sub'), { recursive: true });
  mkdirSync(join(dir, 'built'));
  writeFileSync(join(dir, 'root', 'www', 'index.html'), '<p>index</p>');
  writeFileSync(join(dir, 'root', 'www', 'sub', 'a.js'), 'export default 1;');
  writeFileSync(join(dir, 'root', 'secret.txt'), 'secret');
  writeFileSync(join(dir, 'outside.txt'), 'outside');
  writeFileSync(join(dir, 'built', 'chemoswim.js'), '// built');
  symlinkSync(join(dir, 'root', 'secret.txt'), join(dir, 'root', 'www', 'secret-link.txt'));
  symlinkSync(join(dir, 'outside.txt'), join(dir, 'root', 'www', 'out-link.txt'));
  symlinkSync(join(dir, 'root'), join(dir, 'root', 'www', 'up'));
  symlinkSync(join(dir, 'built'), join(dir, 'root', 'pkg'));
  tree = await serve({ port: 0, quiet: true, root: join(dir, 'root') });
});
after(async () => {
  await new Promise((r) => repo.close(r));
  await new Promise((r) => tree.close(r));
  rmSync(dir, { recursive: true, force: true });
});

test('the demo and the fixtures are served with their MIME types', async () => {
  const r = await get(repo.url, '/www/');
  assert.equal(r.status, 200);
  assert.match(r.headers['content-type'], /text\/html/);
  const js = await get(repo.url, '/www/sdk/index.js');
  assert.equal(js.status, 200);
  assert.match(js.headers['content-type'], /text\/javascript/);
  assert.equal((await get(repo.url, '/tests/browser/fixtures/bare.html')).status, 200);
  assert.equal((await get(repo.url, '/')).status, 302);
  const dirNoSlash = await get(repo.url, '/www');
  assert.equal(dirNoSlash.status, 302);
  assert.equal(dirNoSlash.headers.location, '/www/');
});

test('encoded slashes and dot segments cannot leave the served folders', async () => {
  for (const path of [
    '/www/..%2f.git%2fconfig', '/www/..%2fCargo.toml', '/www/%2e%2e/Cargo.toml', '/www/../Cargo.toml',
    '/pkg/..%2f..%2f..%2fetc%2fpasswd', '/www/..%5cCargo.toml', '/.git/config', '/Cargo.toml',
    '/src/lib.rs', '/tests/browser/helpers.mjs', '/www%2f..%2fCargo.toml', '/www/sdk/..%2f..%2f..%2fREADME.md',
  ]) {
    const r = await get(repo.url, path);
    assert.ok(r.status === 404 || r.status === 403, `${path}: ${r.status}`);
    assert.doesNotMatch(r.body, /\[core\]|\[package\]|chemoswim = /, path);
  }
});

test('symlinks out of the served folders are refused; a served folder that is a symlink works', async () => {
  assert.equal((await get(tree.url, '/www/')).body, '<p>index</p>');
  assert.equal((await get(tree.url, '/www/sub/a.js')).status, 200);
  assert.equal((await get(tree.url, '/www/secret-link.txt')).status, 403);
  assert.equal((await get(tree.url, '/www/out-link.txt')).status, 403);
  assert.equal((await get(tree.url, '/www/up/secret.txt')).status, 403);
  assert.equal((await get(tree.url, '/www/..%2fsecret.txt')).status, 404);
  const built = await get(tree.url, '/pkg/chemoswim.js');
  assert.equal(built.status, 200);
  assert.equal(built.body, '// built');
  assert.equal((await get(tree.url, '/tests/browser/fixtures/none.html')).status, 404);
});

test('a malformed URL is a 400, not a 500', async () => {
  for (const path of ['/www/%E0%A4%A', '/www/%', '/www/%zz', '/www/a%00b']) {
    const r = await get(repo.url, path);
    assert.equal(r.status, 400, path);
    assert.doesNotMatch(r.body, /URIError|at /, path);
  }
});

test('methods other than GET and HEAD get 405', async () => {
  for (const m of ['POST', 'PUT', 'DELETE', 'PATCH', 'OPTIONS']) {
    const r = await get(repo.url, '/www/', m);
    assert.equal(r.status, 405, m);
    assert.equal(r.headers.allow, 'GET, HEAD');
  }
  const head = await get(repo.url, '/www/index.html', 'HEAD');
  assert.equal(head.status, 200);
  assert.equal(head.body, '');
  assert.ok(+head.headers['content-length'] > 0);
});

test('a bad port is a one-line error, no stack trace', () => {
  for (const args of [['--port', 'abc'], ['--port', '-1'], ['--port', '70000'], ['--port', '1.5'], ['--port']]) {
    const r = spawnSync(process.execPath, [join(ROOT, 'scripts', 'serve.mjs'), ...args], { encoding: 'utf8', timeout: 10000 });
    assert.equal(r.status, 2, `${args}: exit ${r.status} ${r.stderr}`);
    assert.match(r.stderr, /^serve\.mjs: --port must be an integer in 0\.\.65535/, args.join(' '));
    assert.doesNotMatch(r.stderr, /\n\s+at /, args.join(' '));
  }
  const env = spawnSync(process.execPath, [join(ROOT, 'scripts', 'serve.mjs')], { encoding: 'utf8', timeout: 10000, env: { ...process.env, PORT: 'x' } });
  assert.equal(env.status, 2);
  assert.match(env.stderr, /PORT must be an integer/);
  assert.equal(parsePort('0'), 0);
  assert.equal(parsePort(8080), 8080);
  assert.throws(() => parsePort('8080abc'), /--port must be an integer/);
});
