// The app every bundler test builds: the package's documented entry points, as a user writes them.
// It reports to window.__chemoswim; tests/npm/helpers.mjs checks the report.
import { init, presets, Simulation } from 'chemoswim';
import { createClient } from 'chemoswim/worker';
import 'chemoswim/embed';

const report = { done: false };
window.__chemoswim = report;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const maxShift = (a, b) => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i])), 0);

try {
  await init();
  report.presets = presets().length;
  // S4 is driven by pretrained policies: Simulation.load fetches the ones it needs
  const sim = await Simulation.load('S4');
  const before = sim.nodes();
  sim.step(20);
  report.sim = { moved: maxShift(before, sim.nodes()), steps: sim.metrics().steps };
  sim.free();

  const client = createClient();
  let frames = 0;
  let first = null;
  let last = null;
  client.addEventListener('frame', (e) => { frames++; first ??= e.detail.nodes; last = e.detail.nodes; });
  await client.load('S1');
  await client.run({ stepsPerSecond: Infinity });
  await sleep(1000);
  await client.pause();
  const m = await client.metrics();
  report.worker = { frames, time: m.time, moved: maxShift(first, last) };
  client.close();
} catch (e) {
  report.error = String(e?.stack ?? e);
}
report.done = true;
