// Training in the page learns: the chain N=9's lower level reaches a forward speed of 0.02 L/T within
// a fixed wall-time budget in headless Chromium, a seed replays a run, the page warns when most
// steps are rejected, and the higher-level trainer starts from a drawn seed it shows.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { setup, ARTIFACTS } from './helpers.mjs';
import { join } from 'node:path';

// The wall-time budget of the speed test. The issue asks for 0.02 L/T within 3 minutes; measured
// on an idle core the chain gets there in well under that (see docs/training.md, "In the browser").
const BUDGET_S = Number(process.env.CHEMOSWIM_TRAIN_BUDGET_S ?? 180);
const TARGET_SPEED = 0.02;

let env;
before(async () => { env = await setup(); });
after(async () => { await env?.close(); });

async function openTrainer(scene) {
  const { page, errors } = await env.page(`/www/#scene=${scene}&autoplay=0`);
  await page.waitForFunction(() => window.chemoswim?.ui?.scene, null, { timeout: 60000 });
  const has = await page.evaluate(() => window.chemoswim.client.hasTraining());
  if (has) await page.waitForFunction(() => !document.querySelector('#train-start').disabled, null, { timeout: 30000 });
  return { page, errors, has };
}

/** Starts training with `seed` ('' for a drawn one) and waits for the first iteration. */
async function start(page, seed, level = 'low') {
  await page.selectOption('#train-level', level);
  await page.fill('#train-seed', String(seed));
  // the page clears the curve only once the worker has started the run: clear it first, so that
  // the wait below does not see the points of the run before
  await page.evaluate(() => { window.chemoswim.curve.points = []; });
  await page.click('#train-start');
  await page.waitForFunction(() => window.chemoswim.curve.points.length >= 1, null, { timeout: 120000 });
}

/** Stops training and waits until the loop has ended (no new points for a while). */
async function stop(page) {
  await page.click('#train-stop');
  let n = -1;
  for (;;) {
    const m = await page.evaluate(() => window.chemoswim.curve.points.length);
    if (m === n) return;
    n = m;
    await page.waitForTimeout(1500);
  }
}

const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;

test('the chain N=9 learns to swim in the page within the wall-time budget', async (t) => {
  const { page, errors, has } = await openTrainer('S1');
  if (!has) { t.skip('the wasm build has no trainer'); await page.close(); return; }
  const t0 = Date.now();
  await start(page, 1);
  // the speed of the last 5 iterations (one iteration's rollout mean is noisy)
  const reached = await page.waitForFunction(({ target }) => {
    const p = window.chemoswim.curve.points;
    if (p.length < 5) return false;
    const s = p.slice(-5).reduce((a, r) => a + r.speed, 0) / 5;
    return s >= target ? { iteration: p[p.length - 1].iteration, speed: s } : false;
  }, { target: TARGET_SPEED }, { timeout: BUDGET_S * 1000, polling: 500 }).then((h) => h.jsonValue()).catch(() => null);
  const wall = (Date.now() - t0) / 1000;
  await stop(page);
  const pts = await page.evaluate(() => window.chemoswim.curve.points);
  const last5 = mean(pts.slice(-5).map((p) => p.speed));
  console.log(`# browser training, chain N=9 lower level, seed 1: ${reached ? `speed ${reached.speed.toFixed(4)} L/T at iteration ${reached.iteration}` : `speed ${last5.toFixed(4)} L/T, target not reached`} after ${wall.toFixed(1)} s (budget ${BUDGET_S} s); ${pts.length} iterations, ${(100 * mean(pts.map((p) => p.rejected))).toFixed(1)} % of steps rejected`);
  await page.locator('#train').screenshot({ path: join(ARTIFACTS, 'train-chain.png') });
  assert.ok(reached, `forward speed ${last5.toFixed(4)} < ${TARGET_SPEED} L/T after ${wall.toFixed(0)} s`);
  assert.equal(await page.isVisible('#train-warn'), false, 'no rejection warning while it swims');
  // the drawn curve has axes: its labels are in the page's text, its seed in the note
  assert.match(await page.textContent('#train-note'), /seed 1\b/);
  assert.match(await page.textContent('#train-progress'), /speed 0\.\d+ L\/T/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a seed replays a run; without one the page draws a seed and shows it', async (t) => {
  const { page, errors, has } = await openTrainer('S1');
  if (!has) { t.skip('the wasm build has no trainer'); await page.close(); return; }
  const run = async (seed) => {
    await start(page, seed);
    await page.waitForFunction(() => window.chemoswim.curve.points.length >= 3, null, { timeout: 120000 });
    await stop(page);
    return page.evaluate(() => ({ seed: window.chemoswim.curve.seed, points: window.chemoswim.curve.points.slice(0, 3) }));
  };
  const drawn = await run('');
  assert.ok(Number.isSafeInteger(drawn.seed), `a drawn seed: ${drawn.seed}`);
  assert.match(await page.textContent('#train-note'), new RegExp(`seed ${drawn.seed}\\b`));
  const again = await run(drawn.seed);
  assert.equal(again.seed, drawn.seed);
  assert.deepEqual(again.points, drawn.points, 'the same seed gives the same curve');
  const other = await run(drawn.seed + 1);
  assert.notDeepEqual(other.points.map((p) => p.mean_reward), drawn.points.map((p) => p.mean_reward), 'another seed, another curve');
  // a scene loaded without a seed draws one too, and reports it
  const sceneSeed = await page.evaluate(async () => (await window.chemoswim.client.load('S1')).config.seed);
  assert.ok(Number.isSafeInteger(sceneSeed), `scene seed ${sceneSeed}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the page warns when most steps are rejected', async (t) => {
  const { page, errors, has } = await openTrainer('S1');
  if (!has) { t.skip('the wasm build has no trainer'); await page.close(); return; }
  assert.equal(await page.isVisible('#train-warn'), false);
  // the page's former setting: the rejection rule at the browser's budget, which locks the chain
  // at its joint limits within ~40 iterations (seed 1; src/train/browser.rs)
  await page.evaluate(() => { window.chemoswim.train.extra = { at_bound: 'reject' }; });
  await start(page, 1);
  await page.waitForSelector('#train-warn', { state: 'visible', timeout: 240000 });
  await stop(page);
  const warn = await page.textContent('#train-warn');
  assert.match(warn, /\d+ % of the steps/);
  const pts = await page.evaluate(() => window.chemoswim.curve.points);
  assert.ok(mean(pts.slice(-10).map((p) => p.rejected)) > 0.5);
  console.log(`# browser training with rejection at the limits: warned at iteration ${pts.length}: ${warn.slice(0, 60)}…`);
  await page.locator('#train').screenshot({ path: join(ARTIFACTS, 'train-rejected.png') });
  assert.deepEqual(errors, []);
  await page.close();
});
