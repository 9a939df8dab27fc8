// The embed from another origin, under a strict CSP: `npm run dist`'s folder is served by one server
// (the "CDN", with CORS) and the pages embedding it by another (a different port is a different
// origin). Each page's CSP allows 'wasm-unsafe-eval' and nothing looser. Also: the error message and
// event for a wrong wasm URL, the iframe, pausing off-screen and in a hidden tab, reduced motion and
// the default real-time speed.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import { join, relative, sep } from 'node:path';
import { dist } from '../../scripts/dist.mjs';
import { tempDir, staticServer, closeServer, launch, cleanup } from '../npm/helpers.mjs';
import { ARTIFACTS } from './helpers.mjs';

let cdn, pages, dir, ctx, site, archive, siteFiles;
const listFiles = (d, base = d) => readdirSync(d, { withFileTypes: true }).flatMap((e) => (e.isDirectory() ? listFiles(join(d, e.name), base) : [relative(base, join(d, e.name)).split(sep).join('/')]));
const cspFor = (extra = '') => `default-src 'none'; script-src 'self' ${cdn.url} 'wasm-unsafe-eval'; worker-src blob:${extra}`;

// A classic script on the page's origin that records the element's events and CSP violations.
const PROBE = `window.__events = [];
for (const type of ['load', 'error']) document.addEventListener(type, (e) => {
  if (e.target?.localName === 'chemoswim-demo') window.__events.push({ type, id: e.target.id, message: e.detail?.message ?? null });
}, true);
document.addEventListener('securitypolicyviolation', (e) => window.__events.push({ type: 'csp', directive: e.violatedDirective, uri: e.blockedURI }));
addEventListener('DOMContentLoaded', () => { for (const s of document.querySelectorAll('[data-height]')) s.style.height = s.dataset.height; });
`;

const page = (body, { embed = true } = {}) => `<!doctype html><html lang="en"><head><meta charset="utf-8"><title>embed test</title>
<script src="/probe.js"></script>${embed ? `\n<script type="module" src="${cdn.url}/chemoswim/www/embed.js"></script>` : ''}</head><body>${body}</body></html>`;

before(async () => {
  dir = tempDir('embed-origin');
  cdn = await staticServer(dir, {
    headers: (path) => ({
      'access-control-allow-origin': '*',
      // the iframe page itself under the strictest CSP it can run with
      ...(path.endsWith('/embed.html') ? { 'content-security-policy': "default-src 'none'; script-src 'self' 'wasm-unsafe-eval'; worker-src blob:" } : {}),
    }),
  });
  // the folder as an admin would put it: http://cdn/chemoswim/
  ({ site, archive } = dist(join(dir, 'out')));
  siteFiles = listFiles(site);
  renameSync(site, join(dir, 'chemoswim'));
  const csp = {
    '/no-blob.html': `default-src 'none'; script-src 'self' ${cdn.url} 'wasm-unsafe-eval'`,
    '/wrong-wasm.html': cspFor(`; connect-src ${cdn.url}`),
    '/iframe.html': `default-src 'none'; script-src 'self'; frame-src ${cdn.url}`,
  };
  const root = join(dir, 'pages');
  mkdirSync(root);
  pages = { dir: root, server: await staticServer(root, { headers: (path) => ({ 'content-security-policy': csp[path] ?? cspFor() }) }) };
  writeFileSync(join(pages.dir, 'probe.js'), PROBE);
  writeFileSync(join(pages.dir, 'strict.html'), page('<chemoswim-demo id="demo" scene="S1" autoplay controls></chemoswim-demo><div data-height="4000px"></div>'));
  writeFileSync(join(pages.dir, 'no-blob.html'), page('<chemoswim-demo id="demo" scene="S1" autoplay></chemoswim-demo>'));
  writeFileSync(join(pages.dir, 'wrong-wasm.html'), page(`<chemoswim-demo id="demo" scene="S1" autoplay wasm="${cdn.url}/chemoswim/pkg/missing.wasm"></chemoswim-demo>`));
  writeFileSync(join(pages.dir, 'iframe.html'), page(`<iframe src="${cdn.url}/chemoswim/www/embed.html?scene=S4&controls=1" width="640" height="360" title="chemoswim"></iframe>`, { embed: false }));
  ctx = await launch();
  mkdirSync(ARTIFACTS, { recursive: true });
});

after(async () => {
  await ctx?.close();
  if (pages?.server) await closeServer(pages.server);
  if (cdn) await closeServer(cdn);
  cleanup(dir);
});

async function open(path, context = ctx) {
  const p = await context.newPage();
  const errors = [];
  p.on('pageerror', (e) => errors.push(String(e)));
  p.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await p.goto(`${pages.server.url}${path}`);
  return { p, errors };
}

const simTime = (p, sel = '#demo') => p.evaluate((s) => document.querySelector(s).client.metrics().then((m) => m.time), sel);
const events = (p) => p.evaluate(() => window.__events);

test('the element from another origin runs under a CSP of script-src + wasm-unsafe-eval + worker-src blob:', async () => {
  const { p, errors } = await open('/strict.html');
  await p.waitForFunction(() => document.querySelector('#demo')?.running, null, { timeout: 30000 });
  assert.equal(await p.evaluate(() => document.querySelector('#demo').client.failure), null);
  // default speed: real time (one time unit per second), not as fast as possible
  const t0 = await simTime(p);
  await p.waitForTimeout(2000);
  const t1 = await simTime(p);
  assert.ok(t1 - t0 > 1.2 && t1 - t0 < 2.8, `real time by default: ${(t1 - t0).toFixed(2)} time units in 2 s`);
  const ev = await events(p);
  assert.deepEqual(ev.filter((e) => e.type !== 'load'), [], 'no error event, no CSP violation');
  assert.ok(ev.some((e) => e.type === 'load'), 'a load event');
  assert.deepEqual(errors, []);
  assert.ok(cdn.requests.includes('/chemoswim/pkg/chemoswim_bg_inline.js') && cdn.requests.some((r) => r.startsWith('/chemoswim/pkg/policies/')), `the module and the policies came from the other origin: ${cdn.requests}`);
  await p.screenshot({ path: join(ARTIFACTS, 'embed-cross-origin.png') });

  // off-screen: paused; back on screen: running again
  await p.evaluate(() => window.scrollTo(0, 3000));
  await p.waitForFunction(() => !document.querySelector('#demo').running, null, { timeout: 5000 });
  const s0 = await simTime(p);
  await p.waitForTimeout(800);
  assert.equal(await simTime(p), s0, 'no time advances while scrolled out of view');
  assert.equal(await p.evaluate(() => document.querySelector('#demo').playing), true, 'still playing, only suspended');
  await p.evaluate(() => window.scrollTo(0, 0));
  await p.waitForFunction(() => document.querySelector('#demo').running, null, { timeout: 5000 });
  const s1 = await simTime(p);
  await p.waitForTimeout(600);
  assert.ok((await simTime(p)) > s1, 'advances again once back in view');

  // a hidden tab. Headless Chromium keeps every tab visible (bringToFront of another one changes
  // nothing), so the page's visibility is overridden and visibilitychange fired as the browser does
  const hide = (hidden) => p.evaluate((h) => {
    Object.defineProperty(document, 'visibilityState', { configurable: true, get: () => (h ? 'hidden' : 'visible') });
    Object.defineProperty(document, 'hidden', { configurable: true, get: () => h });
    document.dispatchEvent(new Event('visibilitychange'));
  }, hidden);
  await hide(true);
  await p.waitForFunction(() => !document.querySelector('#demo').running, null, { timeout: 5000 });
  const h0 = await simTime(p);
  await p.waitForTimeout(800);
  assert.equal(await simTime(p), h0, 'no time advances while the tab is hidden');
  await hide(false);
  await p.waitForFunction(() => document.querySelector('#demo').running, null, { timeout: 5000 });
  const h1 = await simTime(p);
  await p.waitForTimeout(600);
  assert.ok((await simTime(p)) > h1, 'advances again once the tab is visible');
  await p.close();
});

test('without worker-src blob: the element says so (message and error event)', async () => {
  const { p } = await open('/no-blob.html');
  await p.waitForFunction(() => window.__events.some((e) => e.type === 'error'), null, { timeout: 20000 });
  const err = (await events(p)).find((e) => e.type === 'error');
  assert.match(err.message, /worker-src blob:/);
  const shown = await p.evaluate(() => { const m = document.querySelector('#demo').shadowRoot.querySelector('.msg'); return { hidden: m.hidden, text: m.textContent }; });
  assert.equal(shown.hidden, false);
  assert.match(shown.text, /worker-src blob:/);
  await p.close();
});

test('a wrong wasm URL: a visible message and an error event, once', async () => {
  const { p } = await open('/wrong-wasm.html');
  await p.waitForFunction(() => window.__events.some((e) => e.type === 'error'), null, { timeout: 20000 });
  await p.waitForTimeout(300);
  const errs = (await events(p)).filter((e) => e.type === 'error');
  assert.equal(errs.length, 1, `one error event: ${JSON.stringify(errs)}`);
  assert.match(errs[0].message, /missing\.wasm.*HTTP 404/);
  const msg = p.locator('#demo .msg');
  assert.ok(await msg.isVisible(), 'the message is visible');
  assert.match(await msg.textContent(), /could not load the WebAssembly module.*missing\.wasm/);
  await p.screenshot({ path: join(ARTIFACTS, 'embed-wrong-wasm.png') });
  await p.close();
});

test('the iframe from another origin runs (its own page under a strict CSP)', async () => {
  const { p, errors } = await open('/iframe.html');
  const frame = p.frames().find((f) => f.url().startsWith(cdn.url));
  assert.ok(frame, 'the iframe loaded');
  await frame.waitForFunction(() => document.querySelector('chemoswim-demo')?.running, null, { timeout: 30000 });
  const t = () => frame.evaluate(() => document.querySelector('chemoswim-demo').client.metrics().then((m) => m.time));
  const t0 = await t();
  await p.waitForTimeout(1000);
  assert.ok((await t()) > t0, 'the embedded scene advances');
  assert.equal(await frame.evaluate(() => document.querySelector('chemoswim-demo').getAttribute('scene')), 'S4');
  assert.deepEqual(errors, []);
  await p.screenshot({ path: join(ARTIFACTS, 'embed-iframe-cross-origin.png') });
  await p.close();
});

test('prefers-reduced-motion: no autoplay, a still frame and a play button', async () => {
  const reduced = await launch({ reducedMotion: 'reduce' });
  try {
    const { p, errors } = await open('/strict.html', reduced);
    await p.waitForFunction(() => window.__events.some((e) => e.type === 'load'), null, { timeout: 30000 });
    await p.waitForTimeout(800);
    const el = await p.evaluate(() => ({ running: document.querySelector('#demo').running, playing: document.querySelector('#demo').playing }));
    assert.deepEqual(el, { running: false, playing: false });
    assert.equal(await simTime(p), 0, 'the scene has not advanced');
    const start = p.locator('#demo .start');
    assert.ok(await start.isVisible(), 'a play button over the still frame');
    // the still frame is drawn: the canvas is not blank
    const inked = await p.evaluate(() => {
      const c = document.querySelector('#demo').shadowRoot.querySelector('canvas');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] < 600) n++;
      return n;
    });
    assert.ok(inked > 50, `the still frame shows the robot (${inked} dark pixels)`);
    await p.screenshot({ path: join(ARTIFACTS, 'embed-reduced-motion.png') });
    await start.click();
    await p.waitForFunction(() => document.querySelector('#demo').running, null, { timeout: 5000 });
    await p.waitForTimeout(600);
    assert.ok((await simTime(p)) > 0, 'plays after the click');
    assert.ok(!(await start.isVisible()), 'the play button is gone');
    assert.deepEqual(errors, []);
    await p.close();
  } finally {
    await reduced.close();
  }
});

test('npm run dist: the zip holds the folder; its example page runs and lists the gallery', async () => {
  // the zip's central directory: every file of dist/chemoswim/, under chemoswim/
  const zip = readFileSync(archive);
  const end = zip.lastIndexOf(Buffer.from([0x50, 0x4b, 0x05, 0x06]));
  const count = zip.readUInt16LE(end + 10);
  let at = zip.readUInt32LE(end + 16);
  const names = [];
  for (let i = 0; i < count; i++) {
    assert.equal(zip.readUInt32LE(at), 0x02014b50, 'a central directory entry');
    const n = zip.readUInt16LE(at + 28), extra = zip.readUInt16LE(at + 30), comment = zip.readUInt16LE(at + 32);
    names.push(zip.subarray(at + 46, at + 46 + n).toString());
    at += 46 + n + extra + comment;
  }
  assert.deepEqual(names.sort(), siteFiles.map((f) => `chemoswim/${f}`).sort());
  for (const f of ['index.html', 'README.txt', 'LICENSE', 'www/embed.js', 'www/embed.html', 'www/index.html', 'pkg/chemoswim_bg.wasm', 'pkg/policies/flagellar9-propel.json']) assert.ok(siteFiles.includes(f), `${f} in dist/chemoswim/`);

  const p = await ctx.newPage();
  const errors = [];
  p.on('pageerror', (e) => errors.push(String(e)));
  p.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await p.goto(`${cdn.url}/chemoswim/`);
  await p.waitForFunction(() => document.querySelector('#scene').options.length >= 13, null, { timeout: 30000 });
  const movies = await p.evaluate(() => [...document.querySelector('#scene').options].map((o) => o.value));
  assert.deepEqual(movies, Array.from({ length: 13 }, (_, i) => `S${i + 1}`));
  await p.waitForFunction(() => document.querySelector('#demo').running, null, { timeout: 30000 });
  assert.match(await p.textContent('#snippet-element'), new RegExp(`${cdn.url}/chemoswim/www/embed.js`));
  assert.deepEqual(errors, []);
  await p.close();
});
