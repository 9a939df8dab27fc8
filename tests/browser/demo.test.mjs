// Browser tests: the demo, the worker runtime and the embed element in Debian's Chromium (headless).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { setup, canvasSignature, diff, percentile, ARTIFACTS } from './helpers.mjs';

let env;
before(async () => { env = await setup(); });
after(async () => { await env?.close(); });

const shot = (page, name) => page.screenshot({ path: join(ARTIFACTS, `${name}.png`) });
const ready = (page) => page.waitForFunction(() => window.chemoswim?.ui?.scene && window.chemoswim.ui.latest, null, { timeout: 30000 });

test('the gallery loads without console errors', async () => {
  const { page, errors } = await env.page('/www/');
  await ready(page);
  const movies = await page.locator('#gallery .movie').allTextContents();
  assert.ok(movies.length >= 11, `${movies.length} gallery items`);
  for (let i = 1; i <= 11; i++) assert.ok(movies.includes(`S${i}`), `gallery has S${i}`);
  assert.match(await page.textContent('#status'), /chemoswim \d|loaded/);
  await page.waitForTimeout(500);
  await shot(page, 'gallery');
  assert.deepEqual(errors, []);
  await page.close();
});

test("a scene's canvas is drawn and changes between frames", async () => {
  const { page, errors } = await env.page('/www/#scene=S1');
  await ready(page);
  await page.waitForTimeout(500);
  const a = await canvasSignature(page, '#view');
  await page.waitForTimeout(1500);
  const b = await canvasSignature(page, '#view');
  const d = diff(a, b);
  assert.ok(d > 1000, `canvas pixels change between frames (diff ${d})`);
  await shot(page, 'scene-s1');
  assert.deepEqual(errors, []);
  await page.close();
});

test("the robot's distance to the source shrinks", async () => {
  const { page, errors } = await env.page('/www/#scene=S4&autoplay=0');
  await ready(page);
  const d0 = await page.evaluate(() => window.chemoswim.client.metrics().then((m) => m.distance_to_target));
  const d1 = await page.evaluate(() => window.chemoswim.client.step(200).then((m) => m.distance_to_target));
  console.log(`# S4 distance to target: ${d0.toFixed(3)} -> ${d1.toFixed(3)} after 200 control steps`);
  assert.ok(d1 < d0 - 0.1, `distance shrinks (${d0} -> ${d1})`);
  await page.waitForTimeout(300);
  await shot(page, 'distance-s4');
  assert.deepEqual(errors, []);
  await page.close();
});

test('train mode runs iterations and its curve grows', async (t) => {
  const { page, errors } = await env.page('/www/#scene=S1&autoplay=0');
  await ready(page);
  const has = await page.evaluate(() => window.chemoswim.client.hasTraining());
  if (!has) {
    t.skip('the wasm build has no trainer');
    await page.close();
    return;
  }
  await page.waitForFunction(() => !document.querySelector('#train-start').disabled, null, { timeout: 10000 });
  const before = await canvasSignature(page, '#curve');
  await page.click('#train-start');
  await page.waitForFunction(() => window.chemoswim.curve.points.length >= 2, null, { timeout: 60000 });
  const mid = await page.evaluate(() => window.chemoswim.curve.points.length);
  await page.waitForFunction((n) => window.chemoswim.curve.points.length >= n + 2, mid, { timeout: 60000 });
  await page.click('#train-stop');
  const pts = await page.evaluate(() => window.chemoswim.curve.points);
  console.log(`# browser training: ${pts.length} iterations, mean reward ${pts[0].mean_reward.toFixed(4)} -> ${pts[pts.length - 1].mean_reward.toFixed(4)}, speed ${pts[0].speed.toFixed(5)} -> ${pts[pts.length - 1].speed.toFixed(5)}`);
  assert.ok(pts.length >= mid + 2, 'the curve grows');
  assert.deepEqual(pts.map((p) => p.iteration).slice(0, 3), [1, 2, 3].slice(0, Math.min(3, pts.length)));
  const after = await canvasSignature(page, '#curve');
  assert.ok(diff(before, after) > 0, 'the learning curve is drawn');
  await shot(page, 'train');
  assert.deepEqual(errors, []);
  await page.close();
});

test('higher-level training: chemotaxis iterations over the pretrained primitives drive the robot', async (t) => {
  const { page, errors } = await env.page('/www/#scene=S4&autoplay=0');
  await ready(page);
  if (!(await page.evaluate(() => window.chemoswim.client.hasTraining()))) {
    t.skip('the wasm build has no trainer');
    await page.close();
    return;
  }
  await page.waitForFunction(() => !document.querySelector('#train-level').disabled, null, { timeout: 10000 });
  await page.selectOption('#train-level', 'high');
  await page.click('#train-start');
  await page.waitForFunction(() => window.chemoswim.curve.points.length >= 3, null, { timeout: 120000 });
  await page.click('#train-stop');
  const pts = await page.evaluate(() => window.chemoswim.curve.points);
  console.log(`# browser higher-level training: ${pts.length} iterations, mean reward ${pts[0].mean_reward.toFixed(4)} -> ${pts[pts.length - 1].mean_reward.toFixed(4)}, distance ${pts[0].distance_to_target.toFixed(3)} -> ${pts[pts.length - 1].distance_to_target.toFixed(3)}`);
  for (const p of pts) assert.ok(Number.isFinite(p.distance_to_target), JSON.stringify(p));
  await page.click('#train-use');
  await page.waitForFunction(() => /trained high-level policy/.test(document.querySelector('#status').textContent), null, { timeout: 10000 });
  assert.equal(await page.evaluate(() => document.querySelector('#status').classList.contains('error')), false);
  const m0 = await page.evaluate(() => window.chemoswim.client.step(25));
  assert.ok(m0.time > 0);
  await shot(page, 'train-high');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the embed element works on a bare HTML page', async () => {
  const { page, errors } = await env.page('/tests/browser/fixtures/bare.html');
  await page.waitForFunction(() => document.querySelector('chemoswim-demo')?.running, null, { timeout: 30000 });
  await page.waitForTimeout(500);
  const a = await canvasSignature(page, 'canvas', 'chemoswim-demo');
  await page.waitForTimeout(1200);
  const b = await canvasSignature(page, 'canvas', 'chemoswim-demo');
  assert.ok(diff(a, b) > 500, 'the embedded canvas animates');
  const info = await page.evaluate(() => document.querySelector('chemoswim-demo').shadowRoot.querySelector('.info').textContent);
  assert.match(info, /t \d/);
  await shot(page, 'embed-bare');
  assert.deepEqual(errors, []);
  await page.close();
  const frame = await env.page('/www/embed.html?scene=S5');
  await frame.page.waitForFunction(() => document.querySelector('chemoswim-demo')?.running, null, { timeout: 30000 });
  await frame.page.waitForTimeout(800);
  await shot(frame.page, 'embed-iframe-page');
  assert.deepEqual(frame.errors, []);
  await frame.page.close();
});

test('a crashed worker is reported and restarted with the scene reloaded', async () => {
  const { page } = await env.page('/www/#scene=S4&autoplay=0');
  await ready(page);
  const r = await page.evaluate(async () => {
    const c = window.chemoswim.client;
    await c.step(3);
    const crash = new Promise((ok) => c.addEventListener('crash', (e) => ok(e.detail.message), { once: true }));
    const restart = new Promise((ok) => c.addEventListener('restart', ok, { once: true }));
    const rejected = await c.__panic().then(() => 'resolved', (e) => `${e.name}: ${e.message}`);
    const message = await crash;
    await restart;
    const m = await c.metrics();
    return { rejected, message, steps: m.steps, status: document.querySelector('#status').textContent };
  });
  assert.match(r.rejected, /ChemoswimCrash:[\s\S]*deliberate panic/);
  assert.match(r.message, /deliberate panic/);
  assert.equal(r.steps, 0, 'the scene was reloaded in the new worker');
  await page.close();
});

test('main-thread frame times while the worker runs at full speed; phone layout', async () => {
  const { page, errors } = await env.page('/www/#scene=S1&speed=max');
  await ready(page);
  await page.waitForTimeout(1000);
  const r = await page.evaluate(async () => {
    const ui = window.chemoswim.ui;
    const m0 = await window.chemoswim.client.metrics();
    const t0 = performance.now();
    ui.frameTimes.length = 0;
    await new Promise((ok) => setTimeout(ok, 4000));
    const m1 = await window.chemoswim.client.metrics();
    return { times: [...ui.frameTimes], steps: m1.steps - m0.steps, seconds: (performance.now() - t0) / 1000 };
  });
  const p50 = percentile(r.times, 0.5), p95 = percentile(r.times, 0.95);
  const stepsPerS = r.steps / r.seconds;
  console.log(`# main-thread frame time over ${r.times.length} frames: p50 ${p50.toFixed(1)} ms, p95 ${p95.toFixed(1)} ms; worker ${stepsPerS.toFixed(0)} control steps/s (chain N=9, in the browser)`);
  // the native benchmark's scenes inside the page's worker (compare with `chemoswim bench`)
  await page.evaluate(() => window.chemoswim.client.pause());
  const bench = await page.evaluate(async () => {
    const c = window.chemoswim.client;
    return { chain: await c.bench('flagellar', 9, 2), ring: await c.bench('ameboid', 20, 2) };
  });
  console.log(`# worker benchmark scene (chemoswim bench): chain N=9 ${bench.chain.toFixed(0)}, ring N=20 ${bench.ring.toFixed(0)} control steps/s`);
  assert.ok(bench.chain > 0 && bench.ring > 0);
  writeFileSync(join(ARTIFACTS, 'browser-bench.json'), JSON.stringify({ frame_ms_p50: p50, frame_ms_p95: p95, frames: r.times.length, worker_s1_steps_per_s: stepsPerS, worker_bench_chain_steps_per_s: bench.chain, worker_bench_ring_steps_per_s: bench.ring }, null, 2));
  assert.ok(r.times.length > 20, 'requestAnimationFrame keeps running');
  assert.ok(r.steps > 0, 'the worker simulates meanwhile');
  assert.ok(p50 < 40, `p50 frame time ${p50} ms`);
  await shot(page, 'frame-times');
  await page.setViewportSize({ width: 390, height: 844 });
  await page.waitForTimeout(500);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(overflow <= 1, `no horizontal scrolling at phone width (overflow ${overflow}px)`);
  await page.screenshot({ path: join(ARTIFACTS, 'phone.png'), fullPage: true });
  assert.deepEqual(errors, []);
  await page.close();
});
