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
  status(`${p.movie} loaded`);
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
const curve = { points: [], series: 'speed' };
window.chemoswim.curve = curve;
function drawCurve() {
  const c = $('curve');
  const r = c.getBoundingClientRect();
  c.width = r.width * devicePixelRatio; c.height = r.height * devicePixelRatio;
  const g = c.getContext('2d');
  g.fillStyle = '#fff'; g.fillRect(0, 0, c.width, c.height);
  const pts = curve.points;
  if (pts.length < 1) return;
  const pad = 10 * devicePixelRatio;
  const series = [['mean_reward', '#1468b4'], [curve.series, '#d9412b']];
  for (const [key, color] of series) {
    const ys = pts.map((p) => p[key]).filter(Number.isFinite);
    if (!ys.length) continue;
    const lo = Math.min(...ys), hi = Math.max(...ys);
    g.strokeStyle = color; g.lineWidth = 2 * devicePixelRatio; g.beginPath();
    pts.forEach((p, i) => {
      const x = pad + (c.width - 2 * pad) * (pts.length > 1 ? i / (pts.length - 1) : 0);
      const y = c.height - pad - (c.height - 2 * pad) * (hi > lo ? (p[key] - lo) / (hi - lo) : 0.5);
      i ? g.lineTo(x, y) : g.moveTo(x, y);
    });
    g.stroke();
  }
  g.fillStyle = '#66707c'; g.font = `${11 * devicePixelRatio}px system-ui`;
  g.fillText(`iteration ${pts.length} · reward (blue) · ${curve.series.replace(/_/g, ' ')} (red)`, pad, pad + 8 * devicePixelRatio);
}

// A short in-browser budget per PPO iteration: lower level 4 environments x 64 control steps; higher
// level 4 environments x 16 decisions (each one primitive run for T control steps).
const TRAIN_BUDGET = {
  low: { num_envs: 4, steps_per_env: 64, minibatch_size: 64 },
  high: { num_envs: 4, steps_per_env: 16, minibatch_size: 32, update_epochs: 4 },
};

async function setupTraining() {
  const has = await client.hasTraining();
  if (!has) { $('train-note').textContent = 'This build has no in-browser trainer.'; return; }
  const describe = () => ($('train-note').textContent = $('train-level').value === 'high'
    ? 'Trains the higher-level (chemotaxis) policy of the current robot over its pretrained primitives: reward = rise of the concentration it senses. Curve: reward (blue), distance to the source (red).'
    : 'Trains the lower-level (primitive) policy of the current robot for a short budget, one PPO iteration at a time. Curve: reward (blue), speed (red).');
  describe();
  $('train-level').onchange = describe;
  const buttons = ['train-level', 'train-start', 'train-stop', 'train-use', 'train-export', 'train-import'].map($);
  buttons.forEach((b) => (b.disabled = false));
  let training = false;
  let trainedLevel = 'low';
  // a higher-level policy (discrete adjustment) drives chemotaxis, a lower-level one the hinges
  const driverFor = (policy) => (policy?.action_space?.discrete !== undefined ? { chemotaxis_json: policy } : { policy_json: policy });
  $('train-start').onclick = async () => {
    if (training) return;
    curve.points = [];
    const level = $('train-level').value;
    const robot = ui.scene?.config?.robot ?? 'flagellar';
    const hinges = ui.scene?.config?.hinges ?? (robot === 'ameboid' ? 20 : 9);
    const config = level === 'high' ? { level, robot, hinges } : { level, robot, hinges, skill: 'propel' };
    try {
      await client.train.start({ ...config, ppo: TRAIN_BUDGET[level] });
    } catch (err) { status(err.message, true); return; }
    trainedLevel = level;
    curve.series = level === 'high' ? 'distance_to_target' : 'speed';
    $('train-note').textContent = `training ${robot} N=${hinges} ${level === 'high' ? 'chemotaxis' : 'propulsion'}…`;
    training = true;
    while (training) {
      const [s] = await client.train.iterate(1);
      curve.points.push(s);
      drawCurve();
    }
  };
  $('train-stop').onclick = () => { training = false; $('train-note').textContent = `stopped after ${curve.points.length} ${trainedLevel}-level iterations`; };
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
