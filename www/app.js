// The chemoswim demo: gallery, controls, overlays, live parameters and the in-browser trainer.
// The simulation runs in a module worker (./sdk/worker.js); this thread only draws and handles input.
import { createClient } from './sdk/client.js';
import { createRenderer } from './render.js';

const $ = (id) => document.getElementById(id);
const SPEEDS = [2, 5, 10, 25, 50, 100, 250, 1000, Infinity];
// 5 control steps of dt = 0.2 per second is real time (one time unit 1/Omega_hat per second)
const speedLabel = (r) => (r === Infinity ? 'max' : r === 5 ? 'real time' : `${r / 5}\u00d7 real time`);
/** The slider position for a `speed` deep-link value: "max", "realtime" or control steps per second. */
function speedIndex(v) {
  if (v === 'max') return SPEEDS.length - 1;
  const r = v === 'realtime' ? 5 : Number(v);
  if (!(r > 0)) return null;
  let best = 0;
  SPEEDS.forEach((s, i) => { if (Math.abs(Math.log(s / r)) < Math.abs(Math.log(SPEEDS[best] / r))) best = i; });
  return best;
}

const client = createClient();
const canvas = $('view');
const renderer = createRenderer(canvas);
const ui = { running: false, scene: null, list: [], latest: null, dirty: false, frameTimes: [], lastRaf: 0, frames: 0 };
window.chemoswim = { client, renderer, ui };

function status(text, error = false) {
  $('status').textContent = text;
  $('status').classList.toggle('error', error);
}

// What drives a preset's robot, as a label: prescribed gaits and idle robots are marked as such until
// the learned (pretrained) policies land.
function driverLabel(p) {
  const d = p.config?.driver;
  if (d === 'idle') return { text: 'idle robot (learned policy pending)', warn: true };
  if (d && typeof d === 'object' && 'gait' in d) return { text: `prescribed ${d.gait} gait, not a learned policy`, warn: true };
  if (d && typeof d === 'object' && 'action' in d) return { text: 'held manual action', warn: true };
  return { text: 'learned policy', warn: false };
}

client.addEventListener('frame', (e) => { ui.latest = e.detail; ui.dirty = true; ui.frames++; });
client.addEventListener('crash', (e) => status(`worker crashed (${e.detail.message}); restarting…`, true));
client.addEventListener('restart', () => status('worker restarted, scene reloaded'));
client.addEventListener('error', (e) => status(e.detail.message, true));

function readout(m) {
  $('r-time').textContent = m.time.toFixed(1);
  $('r-speed').textContent = m.speed.toFixed(4);
  $('r-dist').textContent = m.distance_to_target == null ? '—' : m.distance_to_target.toFixed(3);
  $('r-steps').textContent = m.steps;
  $('r-success').hidden = !m.success;
}

function loop(t) {
  if (ui.lastRaf) { ui.frameTimes.push(t - ui.lastRaf); if (ui.frameTimes.length > 2000) ui.frameTimes.shift(); }
  ui.lastRaf = t;
  if (ui.dirty) {
    ui.dirty = false;
    renderer.draw(ui.latest);
    readout(ui.latest.metrics);
    maybeSendView();
  }
  if (t - (ui.fpsAt ?? 0) > 1000) {
    const recent = ui.frameTimes.slice(-60);
    const avg = recent.reduce((a, b) => a + b, 0) / Math.max(1, recent.length);
    $('fps').textContent = `${(1000 / avg).toFixed(0)} fps · ${ui.frames} frames/s from worker`;
    ui.frames = 0;
    ui.fpsAt = t;
  }
  requestAnimationFrame(loop);
}

function maybeSendView(force = false) {
  const v = renderer.fieldRequest(96, force);
  if (v) client.setView(v).catch(() => {});
}

async function load(name) {
  const p = ui.list.find((s) => s.name === name || s.movie === name) ?? ui.list[0];
  ui.scene = p;
  for (const b of document.querySelectorAll('.gallery button')) b.setAttribute('aria-pressed', String(b.dataset.name === p.name));
  $('scene-movie').textContent = p.movie;
  $('scene-title').textContent = p.title;
  const label = driverLabel(p);
  $('scene-label').hidden = !label.warn;
  $('scene-label').textContent = label.text;
  $('scene-title').title = p.description;
  const wasRunning = ui.running;
  ui.running = false;
  const loaded = await client.load(p.name);
  renderer.reset(loaded);
  maybeSendView(true);
  resetParams(loaded.config);
  history.replaceState(null, '', `#scene=${p.movie}`);
  status(`${p.movie} loaded · seed ${loaded.config.seed ?? 1}`);
  if (wasRunning || ui.autoplay) await play(true);
}

async function play(on = !ui.running) {
  ui.running = on;
  $('play').textContent = on ? '❚❚ Pause' : '▶ Play';
  if (on) await client.run({ stepsPerSecond: SPEEDS[+$('speed').value] });
  else await client.pause();
}

// Which live parameters the scene has, and their current values (read from its config).
function paramState(config) {
  const src = config?.sources ?? [];
  const path = src[0]?.path;
  const moving = path && typeof path === 'object' ? Object.values(path)[0] : null;
  const vortex = config?.flow && typeof config.flow === 'object' ? config.flow.cellular_vortex : null;
  return {
    qd: src.length >= 2 ? { value: src[1].strength } : { off: 'no disturbing source in this scene' },
    uv: { value: vortex?.strength ?? 0 },
    us: moving ? { value: moving.speed } : { off: 'the target does not move in this scene' },
    gap: { off: 'no constriction scene in this build' },
  };
}

function resetParams(config) {
  const st = paramState(config);
  const notes = [];
  for (const input of document.querySelectorAll('[data-param]')) {
    const s = st[input.dataset.param] ?? { off: 'unknown' };
    input.disabled = Boolean(s.off);
    input.closest('label').classList.toggle('off', Boolean(s.off));
    input.closest('label').title = s.off ?? '';
    if (s.off) notes.push(`${input.dataset.param}: ${s.off}`);
    if (s.value !== undefined) {
      if (s.value > +input.max) input.max = String(s.value * 2);
      input.value = String(s.value);
    }
    input.nextElementSibling.textContent = s.off ? '—' : (+input.value).toString();
  }
  $('param-note').textContent = notes.join(' · ');
  document.querySelector('.hint').hidden = !(config?.sources?.length);
}

function wire() {
  $('play').onclick = () => play().catch((e) => status(e.message, true));
  $('step').onclick = async () => { if (ui.running) await play(false); await client.step(1); };
  $('reset').onclick = () => load(ui.scene.name);
  $('speed').oninput = () => {
    const r = SPEEDS[+$('speed').value];
    $('speed-out').textContent = speedLabel(r);
    client.setSpeed(r);
  };
  $('speed-out').textContent = speedLabel(SPEEDS[+$('speed').value]);
  for (const cb of document.querySelectorAll('[data-overlay]')) {
    cb.onchange = () => { renderer.state.overlays[cb.dataset.overlay] = cb.checked; maybeSendView(true); renderer.draw(); };
  }
  for (const input of document.querySelectorAll('[data-param]')) {
    input.oninput = async () => {
      input.nextElementSibling.textContent = (+input.value).toString();
      try {
        await client.setParam(input.dataset.param, +input.value);
      } catch (e) {
        input.disabled = true;
        input.closest('label').classList.add('off');
        $('param-note').textContent = `${input.dataset.param}: ${e.message}`;
      }
    };
  }
  let pendingMove = null;
  renderer.enableDrag((i, x, y, s) => {
    // coalesce drags to one request in flight
    if (pendingMove) { pendingMove.next = [i, x, y, s]; return; }
    const send = (args) => {
      pendingMove = client.setSource(...args).catch((e) => status(e.message, true)).finally(() => {
        const next = pendingMove?.next;
        pendingMove = null;
        if (next) send(next);
      });
    };
    send([i, x, y, s]);
  });
  window.addEventListener('resize', () => { renderer.draw(); maybeSendView(true); });
}

function gallery(list) {
  const ul = $('gallery');
  ul.replaceChildren(...list.map((p) => {
    const li = document.createElement('li');
    const b = document.createElement('button');
    b.dataset.name = p.name;
    b.title = p.description;
    const label = driverLabel(p);
    b.innerHTML = `<span class="movie">${p.movie}</span><span class="title"></span><span class="drv ${label.warn ? 'prescribed' : ''}"></span>`;
    b.querySelector('.title').textContent = p.title;
    b.querySelector('.drv').textContent = label.text;
    b.onclick = () => load(p.name).catch((e) => status(e.message, true));
    li.append(b);
    return li;
  }));
}

// ---- training -------------------------------------------------------------------------------------
// The curve: stacked panels in absolute units with their own axes (ticks include 0, so a flat curve
// reads as flat), one point per PPO iteration. `curve.points` holds the rows as the trainer returns
// them (`iteration`, `mean_reward`, `speed` or `distance_to_target`, `rejected`, ...).
const curve = { points: [], series: 'speed', level: 'low', seed: null };
window.chemoswim.curve = curve;
// Extra keys of the trainer's short-form config for scripted runs (e.g. `{at_bound: 'reject'}`).
window.chemoswim.train = { extra: {} };
const PANELS = {
  low: [
    { key: 'speed', label: 'forward speed', unit: 'L/T', color: '#d9412b' },
    { key: 'mean_reward', label: 'reward per step', unit: '', color: '#1468b4' },
    { key: 'rejected', label: 'steps rejected', unit: '%', scale: 100, color: '#b25e09', range: [0, 100] },
  ],
  high: [
    { key: 'distance_to_target', label: 'distance to the source', unit: 'L', color: '#d9412b' },
    { key: 'mean_reward', label: 'reward per decision', unit: '', color: '#1468b4' },
  ],
};
// The page warns when more than this fraction of the last REJECT_WINDOW iterations' steps were rejected.
const REJECT_WARN = 0.5;
const REJECT_WINDOW = 10;

/** About `n` round tick values covering [lo, hi]. */
function ticks(lo, hi, n = 4) {
  const span = hi - lo || Math.abs(hi) || 1;
  const raw = span / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((v) => v >= raw) ?? 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return { values: out, step };
}
const fmtTick = (v, step) => (v === 0 ? '0' : Math.abs(v) >= 1e4 || (step < 1e-3 && v !== 0) ? v.toExponential(1) : v.toFixed(Math.max(0, -Math.floor(Math.log10(step) + 1e-9))));

function drawCurve() {
  const c = $('curve');
  const r = c.getBoundingClientRect();
  const dpr = devicePixelRatio;
  c.width = Math.max(1, r.width * dpr); c.height = Math.max(1, r.height * dpr);
  const g = c.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  const W = r.width, H = r.height;
  g.fillStyle = '#fff'; g.fillRect(0, 0, W, H);
  const pts = curve.points;
  const panels = PANELS[curve.level] ?? PANELS.low;
  const left = 46, right = 8, top = 4, bottom = 26, gap = 18;
  const ph = (H - top - bottom - gap * (panels.length - 1)) / panels.length;
  const n = pts.length;
  const xmax = Math.max(2, n);
  const xt = ticks(1, xmax, 4);
  const X = (i) => left + (W - left - right) * (xmax > 1 ? (i - 1) / (xmax - 1) : 0);
  g.font = '10px system-ui'; g.textBaseline = 'middle';
  panels.forEach((p, k) => {
    const y0 = top + k * (ph + gap);
    const scale = p.scale ?? 1;
    const ys = pts.map((q) => q[p.key] * scale).filter(Number.isFinite);
    let [lo, hi] = p.range ?? [Math.min(0, ...ys), Math.max(0, ...ys)];
    if (!(hi > lo)) { lo = Math.min(lo, 0); hi = lo + 1; }
    const yt = ticks(lo, hi, 3);
    lo = Math.min(lo, yt.values[0]); hi = Math.max(hi, yt.values[yt.values.length - 1]);
    const Y = (v) => y0 + ph - (ph * (v - lo)) / (hi - lo);
    g.strokeStyle = '#e2e2dc'; g.lineWidth = 1; g.fillStyle = '#66707c'; g.textAlign = 'right';
    for (const v of yt.values) {
      const y = Math.round(Y(v)) + 0.5;
      g.beginPath(); g.moveTo(left, y); g.lineTo(W - right, y); g.stroke();
      g.fillText(fmtTick(v, yt.step), left - 4, y);
    }
    g.strokeStyle = '#66707c';
    g.beginPath(); g.moveTo(left + 0.5, y0); g.lineTo(left + 0.5, y0 + ph); g.lineTo(W - right, y0 + ph); g.stroke();
    g.textAlign = 'left'; g.fillStyle = p.color;
    g.fillText(`${p.label}${p.unit ? ` (${p.unit})` : ''}`, left + 6, y0 + 7);
    if (ys.length) {
      g.strokeStyle = p.color; g.lineWidth = 1.5; g.beginPath();
      pts.forEach((q, i) => { const y = Y(q[p.key] * scale); i ? g.lineTo(X(i + 1), y) : g.moveTo(X(i + 1), y); });
      g.stroke();
    }
  });
  g.fillStyle = '#66707c'; g.textAlign = 'center';
  for (const v of xt.values) if (v >= 1) g.fillText(String(Math.round(v)), X(v), H - bottom + 8);
  g.fillText('PPO iteration', left + (W - left - right) / 2, H - 7);
}

/** Fraction of the steps rejected over the last REJECT_WINDOW iterations (null when not reported). */
function recentRejected(pts) {
  const tail = pts.slice(-REJECT_WINDOW).map((p) => p.rejected).filter(Number.isFinite);
  return tail.length ? tail.reduce((a, b) => a + b, 0) / tail.length : null;
}

function rejectionWarning() {
  const f = recentRejected(curve.points);
  const w = $('train-warn');
  w.hidden = !(f !== null && f > REJECT_WARN);
  if (!w.hidden) w.textContent = `${Math.round(100 * f)} % of the steps of the last ${Math.min(REJECT_WINDOW, curve.points.length)} iterations were rejected: the hinges sit at their limits, each rejected step is replaced by the null action, and the robot does not move. Restart with another seed; for the chain, keep the default (hinges hold at their limits).`;
}

async function setupTraining() {
  const has = await client.hasTraining();
  if (!has) { $('train-note').textContent = 'This build has no in-browser trainer.'; return; }
  const describe = () => ($('train-note').textContent = $('train-level').value === 'high'
    ? 'Trains the higher-level (chemotaxis) policy of the current robot over its pretrained primitives, 4 environments x 32 decisions per PPO iteration: reward = rise of the concentration it senses.'
    : 'Trains the lower-level (primitive) policy of the current robot, 4 environments x 64 control steps per PPO iteration: reward = front-minus-rear pressure. The chain\'s hinges hold at their limits; the ring\'s steps out of its box are rejected and cost a penalty of 1.');
  describe();
  $('train-level').onchange = describe;
  const buttons = ['train-level', 'train-seed', 'train-start', 'train-stop', 'train-use', 'train-export', 'train-import'].map($);
  buttons.forEach((b) => (b.disabled = false));
  let training = false;
  let trainedLevel = 'low';
  // a higher-level policy (discrete adjustment) drives chemotaxis, a lower-level one the hinges
  const driverFor = (policy) => (policy?.action_space?.discrete !== undefined ? { chemotaxis_json: policy } : { policy_json: policy });
  const progress = (t0) => {
    const last = curve.points[curve.points.length - 1];
    const secs = (performance.now() - t0) / 1000;
    const value = curve.level === 'high'
      ? `distance ${last.distance_to_target.toFixed(2)} L`
      : `speed ${last.speed.toFixed(4)} L/T, ${Math.round(100 * last.rejected)} % rejected`;
    $('train-progress').textContent = `iteration ${last.iteration} · ${secs.toFixed(0)} s · ${value} · seed ${curve.seed}`;
  };
  $('train-start').onclick = async () => {
    if (training) return;
    const level = $('train-level').value;
    const robot = ui.scene?.config?.robot ?? 'flagellar';
    const hinges = ui.scene?.config?.hinges ?? (robot === 'ameboid' ? 20 : 9);
    const config = { ...(level === 'high' ? { robot, hinges } : { robot, hinges, skill: 'propel' }), ...window.chemoswim.train.extra, level };
    const seedText = $('train-seed').value.trim();
    if (seedText !== '') {
      if (!/^\d+$/.test(seedText) || !Number.isSafeInteger(+seedText)) { status(`seed must be a non-negative integer (got "${seedText}")`, true); return; }
      config.seed = +seedText;
    }
    let started;
    try {
      started = await client.train.start(config);
    } catch (err) { status(err.message, true); return; }
    curve.points = [];
    curve.level = level;
    curve.seed = started?.seed ?? null;
    trainedLevel = level;
    curve.series = level === 'high' ? 'distance_to_target' : 'speed';
    $('train-note').textContent = `training ${robot} N=${hinges} ${level === 'high' ? 'chemotaxis' : 'propulsion'} with seed ${curve.seed} (enter it as the seed to replay this run)`;
    rejectionWarning();
    training = true;
    const t0 = performance.now();
    while (training) {
      const [s] = await client.train.iterate(1);
      curve.points.push(s);
      drawCurve();
      rejectionWarning();
      progress(t0);
    }
    $('train-note').textContent = `stopped after ${curve.points.length} ${trainedLevel}-level iterations (seed ${curve.seed}; enter it as the seed to replay this run)`;
  };
  $('train-stop').onclick = () => { training = false; };
  $('train-use').onclick = async () => {
    try {
      await client.setDriver(driverFor(JSON.parse(await client.train.policy())));
      status(`driving the robot with the trained ${trainedLevel}-level policy`);
    } catch (err) { status(err.message, true); }
  };
  $('train-export').onclick = async () => {
    const blob = new Blob([await client.train.policy()], { type: 'application/json' });
    const a = Object.assign(document.createElement('a'), { href: URL.createObjectURL(blob), download: `chemoswim-${trainedLevel}-policy.json` });
    a.click();
  };
  $('train-import').onchange = async (e) => {
    try {
      const policy = JSON.parse(await e.target.files[0].text());
      await client.setDriver(driverFor(policy));
      status(`driving the robot with the imported policy`);
    } catch (err) { status(err.message, true); }
  };
}

async function main() {
  wire();
  requestAnimationFrame(loop);
  const [version, list] = await Promise.all([client.version(), client.presets()]);
  ui.list = list;
  gallery(list);
  for (const id of ['play', 'step', 'reset']) $(id).disabled = false;
  status(`chemoswim ${version} · ${list.length} scenes`);
  const params = new URLSearchParams(location.hash.slice(1));
  ui.autoplay = params.get('autoplay') !== '0';
  const si = params.has('speed') ? speedIndex(params.get('speed')) : null;
  if (si !== null) { $('speed').value = String(si); $('speed-out').textContent = speedLabel(SPEEDS[si]); }
  await load(params.get('scene') ?? list[0].name);
  ui.autoplay = false;
  drawCurve();
  await setupTraining();
}

main().catch((e) => status(`failed to start: ${e.message}`, true));
