// Shared setup of the packed-package tests: `npm pack` of the repository, fresh projects under the OS
// temp dir with the tarball installed (`npm install <tarball>`, so `chemoswim` resolves from the
// project's own node_modules), a static server, headless Chromium and the page check every
// bundler test runs. The bundlers themselves are the repository's devDependencies, run with the
// project as their working directory and no config file.
import { spawn, execFileSync } from 'node:child_process';
import { createServer } from 'node:http';
import { mkdtempSync, mkdirSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { readFile, stat } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import { extname, join, normalize, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { CHROMIUM } from '../browser/helpers.mjs';

export const ROOT = fileURLToPath(new URL('../..', import.meta.url));
export const APP = fileURLToPath(new URL('./app/', import.meta.url));
export const BIN = {
  vite: join(ROOT, 'node_modules', 'vite', 'bin', 'vite.js'),
  webpack: join(ROOT, 'node_modules', 'webpack-cli', 'bin', 'cli.js'),
};

/** A new directory under the OS temp dir; removed by `cleanup()`. */
export function tempDir(prefix) {
  return mkdtempSync(join(tmpdir(), `chemoswim-${prefix}-`));
}

/**
 * `npm pack` of the repository into `dir` (the prepack script builds pkg/ first, or fails with a
 * message); returns {tarball, files, size} from npm's JSON report.
 */
export function pack(dir) {
  const out = execFileSync('npm', ['pack', '--json', '--pack-destination', dir], { cwd: ROOT, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 64 << 20 });
  const [info] = JSON.parse(out.slice(out.indexOf('[')));
  return { tarball: join(dir, info.filename), files: info.files.map((f) => f.path), size: info.size, unpackedSize: info.unpackedSize, entryCount: info.entryCount };
}

/**
 * A fresh project in a temp dir with the packed tarball installed; `files` ({relative path: text})
 * are written into it. Returns its directory.
 */
export function project(kind, tarball, files = {}) {
  const dir = tempDir(kind);
  writeFileSync(join(dir, 'package.json'), JSON.stringify({ name: `chemoswim-${kind}-check`, private: true, version: '0.0.0', type: 'module' }, null, 2));
  execFileSync('npm', ['install', '--no-audit', '--no-fund', '--no-package-lock', '--offline', tarball], { cwd: dir, stdio: ['ignore', 'pipe', 'pipe'] });
  if (!existsSync(join(dir, 'node_modules', 'chemoswim', 'package.json'))) throw new Error(`npm install ${tarball} left no node_modules/chemoswim in ${dir}`);
  for (const [path, text] of Object.entries(files)) {
    mkdirSync(join(dir, path, '..'), { recursive: true });
    writeFileSync(join(dir, path), text);
  }
  return dir;
}

export const appFile = (name) => readFileSync(join(APP, name), 'utf8');

/** Runs a command to completion; rejects with its output when it fails or times out. */
export function run(cmd, args, { cwd, timeout = 180000, env = {} } = {}) {
  return new Promise((resolve, reject) => {
    const child = spawn(cmd, args, { cwd, env: { ...process.env, ...env }, stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    child.stdout.on('data', (d) => { out += d; });
    child.stderr.on('data', (d) => { out += d; });
    const timer = setTimeout(() => { child.kill('SIGKILL'); reject(new Error(`${cmd} ${args.join(' ')} timed out after ${timeout} ms:\n${out}`)); }, timeout);
    child.on('close', (code) => {
      clearTimeout(timer);
      if (code === 0) resolve(out);
      else reject(new Error(`${cmd} ${args.join(' ')} exited with ${code}:\n${out}`));
    });
  });
}

/**
 * A long-running command (a dev server): resolves with {child, url} once a line of its output
 * matches `ready` (the first capture group is the URL).
 */
export function startServer(cmd, args, { cwd, ready, timeout = 60000 }) {
  return new Promise((resolve, reject) => {
    const child = spawn(cmd, args, { cwd, env: { ...process.env, NO_COLOR: '1', FORCE_COLOR: '0' }, stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    const timer = setTimeout(() => { child.kill('SIGKILL'); reject(new Error(`${cmd} did not get ready in ${timeout} ms:\n${out}`)); }, timeout);
    const onData = (d) => {
      out += d;
      const m = ready.exec(out);
      if (m) { clearTimeout(timer); resolve({ child, url: m[1], output: () => out }); }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', onData);
    child.on('close', (code) => { clearTimeout(timer); reject(new Error(`${cmd} exited with ${code} before it was ready:\n${out}`)); });
  });
}

export function stopServer(child) {
  return new Promise((resolve) => {
    if (child.exitCode !== null) return resolve();
    child.removeAllListeners('close');
    child.on('close', () => resolve());
    child.kill('SIGTERM');
  });
}

const MIME = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8', '.wasm': 'application/wasm', '.json': 'application/json', '.txt': 'text/plain; charset=utf-8' };

/**
 * A static file server for `root` on 127.0.0.1 (a free port unless given); `headers(path)` adds
 * response headers (CORS, CSP). Resolves to the server, with `url` and `requests` (paths asked for).
 */
export function staticServer(root, { headers = () => ({}), port = 0 } = {}) {
  const requests = [];
  const server = createServer(async (req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    requests.push(path);
    let file = normalize(join(root, path));
    if (!file.startsWith(normalize(root + sep)) && file !== normalize(root)) { res.writeHead(403); return res.end(); }
    const st = await stat(file).catch(() => null);
    if (st?.isDirectory()) file = join(file, 'index.html');
    const body = await readFile(file).catch(() => null);
    if (!body) { res.writeHead(404, headers(path)); return res.end('not found'); }
    res.writeHead(200, { 'content-type': MIME[extname(file)] ?? 'application/octet-stream', 'cache-control': 'no-store', ...headers(path) });
    res.end(body);
  });
  return new Promise((resolve) => server.listen(port, '127.0.0.1', () => {
    server.url = `http://127.0.0.1:${server.address().port}`;
    server.requests = requests;
    resolve(server);
  }));
}

export const closeServer = (server) => new Promise((r) => { server.closeAllConnections?.(); server.close(r); });

/** Headless Chromium with a fresh profile; `options` go to launchPersistentContext (e.g. reducedMotion). */
export async function launch(options = {}) {
  const profile = tempDir('chromium');
  const ctx = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, headless: true, viewport: { width: 1100, height: 700 }, ...options,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const close = ctx.close.bind(ctx);
  ctx.close = async () => { await close(); rmSync(profile, { recursive: true, force: true }); };
  return ctx;
}

/**
 * Opens the app (tests/npm/app/main.js, however it was built) at `url` and waits for its report:
 * the main-thread SDK (`init`, `Simulation.load`, `metrics`), the `chemoswim/worker` client and a
 * `<chemoswim-demo>` from `chemoswim/embed`. Returns {report, demo, errors, failed} where `demo` is the
 * element's simulated time twice, 1.5 s apart, and `requested` every URL the page asked for.
 */
export async function checkApp(ctx, url) {
  const page = await ctx.newPage();
  const errors = [];
  const failed = [];
  const requested = [];
  page.on('request', (r) => requested.push(r.url()));
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('requestfailed', (r) => failed.push(`${r.url()} (${r.failure()?.errorText})`));
  page.on('response', (r) => { if (r.status() >= 400) failed.push(`${r.url()} (HTTP ${r.status()})`); });
  await page.goto(url);
  await page.waitForFunction(() => window.__chemoswim?.done, null, { timeout: 90000 });
  const report = await page.evaluate(() => window.__chemoswim);
  await page.waitForFunction(() => document.querySelector('chemoswim-demo')?.running, null, { timeout: 30000 });
  const time = () => page.evaluate(() => document.querySelector('chemoswim-demo').client.metrics().then((m) => m.time));
  const t0 = await time();
  await page.waitForTimeout(1500);
  const t1 = await time();
  await page.close();
  return { report, demo: [t0, t1], errors, failed, requested };
}

/** The assertions every bundler's page must pass (node:assert passed in to keep this file test-free). */
export function assertApp(assert, { report, demo, errors, failed }, label) {
  assert.equal(report.error, undefined, `${label}: the app threw: ${report.error}`);
  assert.ok(report.presets >= 13, `${label}: presets() lists the gallery (${report.presets})`);
  assert.ok(report.sim.moved > 1e-3, `${label}: Simulation.load('S4') + step(20) moved the robot (max node displacement ${report.sim.moved})`);
  assert.equal(report.sim.steps, 20, `${label}: metrics().steps after step(20)`);
  assert.ok(report.worker.frames >= 3, `${label}: frames arrived from the worker (${report.worker.frames})`);
  assert.ok(report.worker.moved > 1e-3, `${label}: the worker's robot moved (${report.worker.moved})`);
  assert.ok(report.worker.time > 0, `${label}: the worker's scene advanced (t = ${report.worker.time})`);
  assert.ok(demo[1] > demo[0], `${label}: <chemoswim-demo> advances (t ${demo[0]} -> ${demo[1]})`);
  assert.deepEqual(failed, [], `${label}: no request failed`);
  assert.deepEqual(errors, [], `${label}: no error in the console`);
}

/** Serves a built app (`root`, static files), runs it in Chromium and asserts its report. */
export async function checkBuilt(assert, root, label) {
  const server = await staticServer(root);
  const ctx = await launch();
  try {
    assertApp(assert, await checkApp(ctx, `${server.url}/`), label);
  } finally {
    await ctx.close();
    await closeServer(server);
  }
}

export function cleanup(...dirs) {
  for (const d of dirs) if (d) rmSync(d, { recursive: true, force: true });
}

