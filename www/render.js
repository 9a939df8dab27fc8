// The chemoswim canvas renderer: concentration map (fluid only, viridis, with a colour bar and units),
// background vorticity (rotation arrows and a legend), walls, trail, sources and the robot,
// seen through a camera that keeps the robot (and, when they fit, the target) in view.
// Pure drawing: it takes the frames posted by the worker and never touches the simulation.
// The helpers exported beside `createRenderer` are pure functions (no DOM), tested in Node.

const TAU = Math.PI * 2;

// ---- colour maps ------------------------------------------------------------------------------------

// matplotlib's viridis sampled at 10 evenly spaced points (perceptually uniform, monotone in lightness,
// readable in grey and by the colour blind); interpolated linearly in between.
const VIRIDIS = [[68, 1, 84], [72, 40, 120], [62, 73, 137], [49, 104, 142], [38, 130, 142], [31, 158, 137], [53, 183, 121], [109, 205, 89], [180, 222, 44], [253, 231, 37]];
// blue for clockwise (omega < 0), red for counter-clockwise (omega > 0) vorticity
const VORT_NEG = [70, 130, 255];
const VORT_POS = [232, 64, 52];
const VORT_NEG_CSS = `rgb(${VORT_NEG.join(',')})`;
const VORT_POS_CSS = `rgb(${VORT_POS.join(',')})`;
/** Time constant (wall-clock seconds) of the camera's approach to where it should look. */
const CAMERA_TAU = 0.45;

/** Colour at `t` in [0, 1] of a ramp of RGB stops (clamped). */
export function ramp(stops, t) {
  t = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(t));
  const f = t - i;
  const a = stops[i], b = stops[i + 1];
  return [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f];
}
export const viridis = (t) => ramp(VIRIDIS, t);
const VIRIDIS_LUT = Array.from({ length: 256 }, (_, i) => viridis(i / 255).map(Math.round));
/** viridis(t) from a 256-entry table (for the per-pixel map). */
const viridisFast = (t) => VIRIDIS_LUT[Math.round(Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0)) * 255)];

// The robot's colour: a pink far from every viridis colour and from the light background, so the
// robot stands out on any part of the map (and a test can find it in a screenshot).
export const ROBOT_RGB = [255, 46, 136];
const ROBOT = `rgb(${ROBOT_RGB.join(',')})`;
const INK = '#141a22';
const BG = '#fbfbf8';

// ---- colour scale -----------------------------------------------------------------------------------

/** The `p`-quantile (0..1) of a sorted array. */
function quantile(sorted, p) {
  if (!sorted.length) return NaN;
  const x = p * (sorted.length - 1);
  const i = Math.floor(x);
  return i + 1 < sorted.length ? sorted[i] + (sorted[i + 1] - sorted[i]) * (x - i) : sorted[i];
}

/** Percentiles of the colour scale: the bottom 2% and the top 1% of the visible fluid saturate (the
 *  point-source field is singular at the source, so its maximum says nothing about the rest). */
export const SCALE_PERCENTILES = [0.02, 0.99];

/** Quantiles kept by a `rank` scale (its colour bar has that many equal steps). */
const RANK_STEPS = 32;

/**
 * The colour scale for the visible values, or null when nothing is visible:
 * - `{kind: 'log', lo, hi}`: colour linear in log10 C between the percentiles `lo` and `hi` (log10 C);
 * - `{kind: 'linear', lo, hi}`: colour linear in C;
 * - `{kind: 'rank', lo, hi, q}`: colour by percentile rank (histogram equalised): `q` holds the values
 *   at `RANK_STEPS + 1` evenly spaced ranks from the 2nd to the 99th percentile, and every colour step
 *   covers the same share of the fluid in view.
 */
export function colourScale(values, kind = 'log') {
  const v = [];
  for (const x of values) if (Number.isFinite(x) && (kind !== 'log' || x > 0)) v.push(kind === 'log' ? Math.log10(x) : x);
  if (!v.length) return null;
  v.sort((a, b) => a - b);
  const [p0, p1] = SCALE_PERCENTILES;
  let lo = quantile(v, p0), hi = quantile(v, p1);
  if (!(hi > lo)) { const m = Math.abs(lo) || 1; lo -= 0.05 * m; hi += 0.05 * m; }
  if (kind !== 'rank') return { kind, lo, hi };
  const q = Array.from({ length: RANK_STEPS + 1 }, (_, i) => quantile(v, p0 + (p1 - p0) * i / RANK_STEPS));
  q[0] = lo; q[RANK_STEPS] = hi;
  for (let i = 1; i <= RANK_STEPS; i++) if (!(q[i] > q[i - 1])) q[i] = q[i - 1] + (hi - lo) * 1e-9; // strictly rising
  return { kind, lo, hi, q };
}

/** The scale `a` moved a fraction `t` of the way to `b` (same kind): the map changes smoothly. */
export function blendScale(a, b, t) {
  const mix = (x, y) => x + (y - x) * t;
  const s = { kind: b.kind, lo: mix(a.lo, b.lo), hi: mix(a.hi, b.hi) };
  if (b.q) s.q = b.q.map((y, i) => mix(a.q?.[i] ?? y, y));
  return s;
}

/** Position 0..1 of the value `c` on the scale. */
export function scalePosition(scale, c) {
  if (scale.kind === 'rank') {
    const q = scale.q, n = q.length - 1;
    if (!(c > q[0])) return 0;
    if (c >= q[n]) return 1;
    let a = 0, b = n;
    while (b - a > 1) { const m = (a + b) >> 1; if (q[m] <= c) a = m; else b = m; }
    return (a + (c - q[a]) / (q[b] - q[a])) / n;
  }
  const x = scale.kind === 'log' ? (c > 0 ? Math.log10(c) : -Infinity) : c;
  return Math.min(1, Math.max(0, (x - scale.lo) / (scale.hi - scale.lo)));
}

/** About `n` round values between `lo` and `hi` (1, 2, 2.5 or 5 times a power of ten apart). */
export function niceTicks(lo, hi, n = 4) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / Math.max(1, n);
  const p = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * p).find((s) => s >= raw) ?? 10 * p;
  const out = [];
  for (let k = Math.ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k++) out.push(k === 0 ? 0 : Number((k * step).toPrecision(12)));
  return out;
}

/** Tick values (in C) for a scale: decades (and 2, 5 times them) on a log scale, round values on a
 *  linear one, the values at evenly spaced ranks on a rank scale. */
export function scaleTicks(scale, n = 4) {
  if (scale.kind === 'linear') return niceTicks(scale.lo, scale.hi, n);
  if (scale.kind === 'rank') {
    // the values at evenly spaced ranks, rounded to two significant figures
    const out = [];
    for (let i = 0; i <= n; i++) {
      const v = Number(scale.q[Math.round(i * (scale.q.length - 1) / n)].toPrecision(2));
      if (v >= scale.lo && v <= scale.hi && !out.includes(v)) out.push(v);
    }
    return out;
  }
  const span = scale.hi - scale.lo;
  if (span < 1) return niceTicks(10 ** scale.lo, 10 ** scale.hi, n);
  const mult = span < 2 ? [1, 2, 5] : span < 3.5 ? [1, 3] : [1];
  const out = [];
  for (let e = Math.floor(scale.lo); e <= Math.ceil(scale.hi); e++) for (const m of mult) {
    const l = e + Math.log10(m);
    if (l >= scale.lo - 1e-9 && l <= scale.hi + 1e-9) out.push(e < 0 ? m / 10 ** -e : m * 10 ** e);
  }
  return out;
}

/** A short label for a value (3 significant figures at most, exponent form when small or large). */
export function formatValue(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e-2 && a < 1e4) return String(Number(v.toPrecision(3)));
  const [m, e] = v.toExponential(1).split('e');
  return `${m.replace(/\.0$/, '')}e${Number(e)}`;
}

// ---- geometry ---------------------------------------------------------------------------------------

/** Bounding box `[x0, y0, x1, y1]` of a flat `x, y, x, y, ...` array. */
export function bbox(flat) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i + 1 < flat.length; i += 2) {
    x0 = Math.min(x0, flat[i]); x1 = Math.max(x1, flat[i]);
    y0 = Math.min(y0, flat[i + 1]); y1 = Math.max(y1, flat[i + 1]);
  }
  return [x0, y0, x1, y1];
}

/** Mean of the points of a flat `x, y, x, y, ...` array (the robot's nodes: its trail point). */
export function centroid(flat) {
  let x = 0, y = 0;
  const n = flat.length / 2;
  for (let i = 0; i + 1 < flat.length; i += 2) { x += flat[i]; y += flat[i + 1]; }
  return [x / n, y / n];
}

function monotoneInX(w) {
  if (w.length < 2) return false;
  for (let i = 1; i < w.length; i++) if (!(w[i][0] > w[i - 1][0])) return false;
  return true;
}

/** y of the x-monotone polyline `w` at `x` (linear between vertices; null outside its x-range). */
function polylineY(w, x) {
  if (x < w[0][0] || x > w[w.length - 1][0]) return null;
  let a = 0, b = w.length - 1;
  while (b - a > 1) { const m = (a + b) >> 1; if (w[m][0] <= x) a = m; else b = m; }
  const f = (x - w[a][0]) / (w[b][0] - w[a][0] || 1);
  return w[a][1] + (w[b][1] - w[a][1]) * f;
}

/**
 * The fluid region of a scene from its wall polylines. Free space (no walls): everything is fluid. A
 * channel (two x-monotone walls, as `Simulation.walls()` gives them): the fluid lies between the lower
 * and the upper wall over their common x-range; above the upper wall and below the lower one is solid,
 * and past the ends there is no field to show. Returns `{channel, contains(x, y), solid(x, y)}`.
 */
export function fluidRegion(walls = []) {
  if (walls.length === 2 && walls.every(monotoneInX)) {
    const mean = (w) => w.reduce((s, p) => s + p[1], 0) / w.length;
    const [bottom, top] = mean(walls[0]) < mean(walls[1]) ? walls : [walls[1], walls[0]];
    const x0 = Math.max(bottom[0][0], top[0][0]), x1 = Math.min(bottom[bottom.length - 1][0], top[top.length - 1][0]);
    let ymin = Infinity, ymax = -Infinity;
    for (const w of walls) for (const p of w) { ymin = Math.min(ymin, p[1]); ymax = Math.max(ymax, p[1]); }
    const between = (x, y) => {
      if (x < x0 || x > x1) return null;
      return [polylineY(bottom, x), polylineY(top, x), y];
    };
    return {
      channel: { bottom, top, x0, x1, ymin, ymax },
      contains(x, y) { const b = between(x, y); return b !== null && y > b[0] && y < b[1]; },
      solid(x, y) { const b = between(x, y); return b !== null && (y <= b[0] || y >= b[1]); },
    };
  }
  return { channel: null, contains: () => true, solid: () => false };
}

/**
 * Where the camera should look: `{center, width}` (world units across the canvas) so that the world
 * box `box` fits inside the canvas minus `insets` (device pixels, `{l, r, t, b}`) with `pad` world
 * units around it, and is centred in that safe area; the width is at least `minWidth`.
 */
export function frameBox(box, { canvasW, canvasH, insets, pad, minWidth }) {
  const aw = Math.max(1, canvasW - insets.l - insets.r), ah = Math.max(1, canvasH - insets.t - insets.b);
  const bw = box[2] - box[0] + 2 * pad, bh = box[3] - box[1] + 2 * pad;
  const k = Math.min(aw / bw, ah / bh, canvasW / minWidth); // pixels per L
  const width = canvasW / k;
  // the safe area's centre is offset from the canvas centre by half the inset difference
  const ox = (insets.l - insets.r) / 2 / k, oy = (insets.t - insets.b) / 2 / k;
  return { center: [(box[0] + box[2]) / 2 - ox, (box[1] + box[3]) / 2 + oy], width };
}

/** A round length for the scale bar: the largest of 0.1, 0.2, 0.25, 0.5, 1, 2, 5, ... L whose bar is at most `maxPx`. */
export function scaleBarLength(pxPerL, maxPx) {
  const cands = [0.05, 0.1, 0.2, 0.25, 0.5, 1, 2, 5, 10, 20, 50];
  let best = cands[0];
  for (const c of cands) if (c * pxPerL <= maxPx) best = c;
  return best;
}

// ---- the renderer -----------------------------------------------------------------------------------

/**
 * A renderer drawing on `canvas`. Options: `overlays` (which layers start on), `scaleBarBottom` (css px
 * kept free at the bottom, e.g. for a control bar), `follow` (default true: the camera follows the
 * robot and frames the target with it when both fit; false: a fixed view of the start).
 */
export function createRenderer(canvas, options = {}) {
  const ctx = canvas.getContext('2d');
  const off = document.createElement('canvas');
  const offCtx = off.getContext('2d');
  const state = {
    overlays: { concentration: true, vorticity: true, walls: true, trail: true, sources: true, ...(options.overlays ?? {}) },
    center: [0, 0],
    width: 4, // world units across the canvas
    trail: [],
    walls: [],
    fluid: fluidRegion([]),
    frame: null,
    topology: 'flagellar',
    targetRadius: null,
    gridField: false, // the concentration comes from a grid solve (the channel) rather than point sources
    scale: null, // the concentration colour scale in use {kind, lo, hi}
    vortMax: 0,
    camera: { mode: 'follow', last: 0, zoomTo: null, goal: null, vel: [0, 0], anchor: null },
    hover: -1,
    dragging: -1,
  };
  const dpr = () => (typeof devicePixelRatio === 'number' ? devicePixelRatio : 1);
  const now = () => (typeof performance !== 'undefined' ? performance.now() : Date.now());

  function resize() {
    const r = canvas.getBoundingClientRect();
    const w = Math.max(1, Math.round(r.width * dpr()));
    const h = Math.max(1, Math.round(r.height * dpr()));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  }
  const scale = () => canvas.width / state.width;
  const toScreen = (x, y) => [(x - state.center[0]) * scale() + canvas.width / 2, canvas.height / 2 - (y - state.center[1]) * scale()];
  const toWorld = (px, py) => [state.center[0] + (px - canvas.width / 2) / scale(), state.center[1] - (py - canvas.height / 2) / scale()];

  /** The world rectangle on screen, for the worker's field sampling. */
  function viewRect(nx = 96) {
    resize();
    const h = state.width * canvas.height / canvas.width;
    const ny = Math.max(2, Math.round(nx * canvas.height / canvas.width));
    return { x0: state.center[0] - state.width / 2, x1: state.center[0] + state.width / 2, y0: state.center[1] - h / 2, y1: state.center[1] + h / 2, nx, ny };
  }

  let lastField = null;
  /** The grid the worker should sample the fields on (the view plus a 25% margin, so the camera can
   *  pan or zoom before the next request), or null when the last one still covers the view. */
  function fieldRequest(nx = 96, force = false) {
    const r = viewRect(nx);
    const mx = 0.25 * (r.x1 - r.x0), my = 0.25 * (r.y1 - r.y0);
    const v = { x0: r.x0 - mx, x1: r.x1 + mx, y0: r.y0 - my, y1: r.y1 + my, nx: Math.round(r.nx * 1.5), ny: Math.round(r.ny * 1.5) };
    const l = lastField;
    const w = v.x1 - v.x0;
    if (!force && l && Math.abs(v.x0 - l.x0) + Math.abs(v.y0 - l.y0) < 0.08 * w && v.nx === l.nx && v.ny === l.ny && Math.abs(w - (l.x1 - l.x0)) < 0.04 * w) return null;
    lastField = v;
    return { ...v, concentration: state.overlays.concentration, vorticity: state.overlays.vorticity };
  }

  // ---- camera ---------------------------------------------------------------------------------------
  const ring = () => state.topology === 'ameboid';
  /** Device pixels kept free of the robot: the legends at the top, the scale bar at the bottom. */
  function insets() {
    const d = dpr();
    return { l: 14 * d, r: 14 * d, t: legendHeight() + 10 * d, b: ((options.scaleBarBottom ?? 16) + 22) * d };
  }
  const followWidth = () => (ring() ? 2.6 : 4.2);
  const maxWidth = () => (ring() ? 9 : 14);

  /** The view the camera heads for: robot and target framed together when they fit in `maxWidth`,
   *  otherwise the robot alone (the target then gets an arrow at the edge). */
  function desiredView(f) {
    const rb = bbox(f.nodes);
    const pad = ring() ? 0.3 : 0.45;
    const geo = { canvasW: canvas.width, canvasH: canvas.height, insets: insets(), pad, minWidth: followWidth() };
    const follow = options.follow !== false;
    const box = [...rb];
    const ch = state.fluid.channel;
    if (ch) { box[1] = Math.min(box[1], ch.ymin); box[3] = Math.max(box[3], ch.ymax); }
    if (f.sources.length >= 3 && follow) {
      const r = state.targetRadius ?? 0;
      const tb = [Math.min(box[0], f.sources[0] - r), Math.min(box[1], f.sources[1] - r), Math.max(box[2], f.sources[0] + r), Math.max(box[3], f.sources[1] + r)];
      const v = frameBox(tb, geo);
      if (v.width <= maxWidth()) return { ...v, mode: 'frame' };
      return { ...frameBox(box, { ...geo, minWidth: maxWidth() }), mode: 'follow', box };
    }
    return { ...frameBox(box, geo), mode: 'follow', box };
  }

  /** Moves the view (as little as needed) so that every robot node is inside the safe area. */
  function keepRobotInside(f) {
    const ins = insets();
    const rb = bbox(f.nodes);
    const m = 0.04; // L of margin around the body
    const aw = canvas.width - ins.l - ins.r, ah = canvas.height - ins.t - ins.b;
    const need = Math.max((rb[2] - rb[0] + 2 * m) * canvas.width / aw, (rb[3] - rb[1] + 2 * m) * canvas.width / ah);
    if (need > state.width) state.width = need;
    const k = scale();
    const vx0 = state.center[0] - canvas.width / 2 / k + ins.l / k, vx1 = state.center[0] + canvas.width / 2 / k - ins.r / k;
    const vy1 = state.center[1] + canvas.height / 2 / k - ins.t / k, vy0 = state.center[1] - canvas.height / 2 / k + ins.b / k;
    if (rb[0] - m < vx0) state.center[0] -= vx0 - (rb[0] - m);
    else if (rb[2] + m > vx1) state.center[0] += rb[2] + m - vx1;
    if (rb[1] - m < vy0) state.center[1] -= vy0 - (rb[1] - m);
    else if (rb[3] + m > vy1) state.center[1] += rb[3] + m - vy1;
  }

  function updateCamera(f, snap) {
    const cam = state.camera;
    const t = now();
    const dt = snap ? Infinity : Math.min(0.25, Math.max(1e-3, (t - cam.last) / 1000));
    cam.last = t;
    // a fixed view, or a source being dragged: move only to keep the robot in
    if ((options.follow === false || state.dragging >= 0) && !snap) { keepRobotInside(f); return; }
    const want = desiredView(f);
    if (want.mode !== cam.mode || snap) cam.anchor = null;
    cam.mode = want.mode;
    const goal = want.mode === 'follow' && !state.fluid.channel ? deadZone(f, want) : want.center;
    // the goal's velocity (world units per wall-clock second, smoothed over ~1 s): leading the goal by
    // it removes the lag of the exponential approach, so a robot that crosses many L per second at the
    // maximum speed stays where it would be at real time
    if (snap || !cam.goal) cam.vel = [0, 0];
    else {
      const av = 1 - Math.exp(-dt / 0.8);
      for (const k of [0, 1]) cam.vel[k] += ((goal[k] - cam.goal[k]) / dt - cam.vel[k]) * av;
    }
    cam.goal = goal;
    // exponential approach in wall time: no jumps between frames, whatever the simulation speed
    const a = snap ? 1 : 1 - Math.exp(-dt / CAMERA_TAU), az = snap ? 1 : 1 - Math.exp(-dt / 0.9);
    // zoom: out whenever needed, in only when the view is clearly too wide (no breathing with the stroke)
    if (snap || want.width > state.width * 1.001 || want.width < 0.8 * state.width) cam.zoomTo = want.width;
    const zt = cam.zoomTo ?? want.width;
    state.width += (zt - state.width) * az;
    if (Math.abs(zt - state.width) < 1e-3 * zt) cam.zoomTo = null;
    for (const k of [0, 1]) state.center[k] += (goal[k] + cam.vel[k] * CAMERA_TAU - state.center[k]) * a;
    keepRobotInside(f);
  }

  /** In follow mode the camera heads for an anchor that the robot drags along: the anchor stays put
   *  while the robot's centre is within a tenth of the view width of it (the stroke's wiggle does not
   *  shake the picture) and otherwise moves just enough to keep it there. */
  function deadZone(f, want) {
    const cam = state.camera;
    const c = centroid(f.nodes);
    if (!cam.anchor) cam.anchor = [...c];
    const zx = 0.1 * state.width, zy = 0.1 * state.width * canvas.height / canvas.width;
    const dx = c[0] - cam.anchor[0], dy = c[1] - cam.anchor[1];
    if (Math.abs(dx) > zx) cam.anchor[0] += dx - Math.sign(dx) * zx;
    if (Math.abs(dy) > zy) cam.anchor[1] += dy - Math.sign(dy) * zy;
    // want.center puts the robot's box at the middle of the safe area; the same offset (which does not
    // move with the stroke) from the anchor
    const b = want.box;
    return [want.center[0] - (b[0] + b[2]) / 2 + cam.anchor[0], want.center[1] - (b[1] + b[3]) / 2 + cam.anchor[1]];
  }

  function reset(scene) {
    state.trail = [];
    state.walls = scene?.walls ?? [];
    state.fluid = fluidRegion(state.walls);
    const cfg = scene?.config ?? {};
    state.topology = cfg.robot?.topology ?? cfg.robot ?? 'flagellar';
    if (typeof state.topology !== 'string') state.topology = 'flagellar';
    state.targetRadius = cfg.success_radius ?? cfg.target_radius ?? null;
    state.gridField = cfg.constriction != null;
    state.frame = null;
    state.scale = null;
    state.vortMax = 0;
    state.needsFit = true;
    state.camera.goal = null;
    lastField = null;
  }

  // ---- fields ---------------------------------------------------------------------------------------
  /** The world coordinates of grid point (i, j) of a sampled field. */
  const gridX = (f, i) => f.x0 + (f.x1 - f.x0) * i / Math.max(1, f.nx - 1);
  const gridY = (f, j) => f.y0 + (f.y1 - f.y0) * j / Math.max(1, f.ny - 1);

  /** Which grid points of a sampled field lie in the fluid (1) or not (0); cached per grid. */
  let maskCache = { key: '', mask: null };
  function fluidMask(f) {
    const key = `${f.x0},${f.x1},${f.y0},${f.y1},${f.nx},${f.ny},${state.walls.length}`;
    if (maskCache.key === key && maskCache.fluid === state.fluid) return maskCache.mask;
    const mask = new Uint8Array(f.nx * f.ny);
    const ch = state.fluid.channel;
    for (let i = 0; i < f.nx; i++) {
      const x = gridX(f, i);
      // a channel is fluid between its walls at this x; free space is fluid everywhere
      const lo = ch ? (x < ch.x0 || x > ch.x1 ? Infinity : polylineY(ch.bottom, x)) : -Infinity;
      const hi = ch ? (x < ch.x0 || x > ch.x1 ? -Infinity : polylineY(ch.top, x)) : Infinity;
      for (let j = 0; j < f.ny; j++) { const y = gridY(f, j); if (y > lo && y < hi) mask[j * f.nx + i] = 1; }
    }
    maskCache = { key, mask, fluid: state.fluid };
    return mask;
  }

  /** The field's values at (up to about 4000) fluid grid points inside the view. */
  function visibleFluidValues(f) {
    const r = viewRect(2);
    const mask = fluidMask(f);
    const stride = Math.max(1, Math.round(Math.sqrt(f.nx * f.ny / 4000)));
    const out = [];
    for (let j = 0; j < f.ny; j += stride) {
      const y = gridY(f, j);
      if (y < r.y0 || y > r.y1) continue;
      for (let i = 0; i < f.nx; i += stride) {
        const x = gridX(f, i);
        if (x >= r.x0 && x <= r.x1 && mask[j * f.nx + i]) out.push(f.data[j * f.nx + i]);
      }
    }
    return out;
  }

  /** Follows the visible range of the concentration, smoothly (the map does not flicker while the
   *  camera pans). Point sources (C ~ Q / 4 pi r) are shown on a log scale; the channel's grid solve,
   *  nearly uniform past the throat (C within 5% of the patch's 1) and steep in it, by rank, so that
   *  both halves show their gradient. */
  function updateScale(f, dt) {
    const s = colourScale(visibleFluidValues(f), state.gridField ? 'rank' : 'log');
    if (!s) return;
    if (!state.scale || dt === Infinity) { state.scale = s; return; }
    state.scale = blendScale(state.scale, s, 1 - Math.exp(-dt / 0.6));
  }

  function putField(f, paint) {
    const { nx, ny, data } = f;
    if (off.width !== nx || off.height !== ny) { off.width = nx; off.height = ny; }
    const img = offCtx.createImageData(nx, ny);
    const px = img.data;
    const filled = new Uint8Array(nx * ny);
    const mask = fluidMask(f);
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const k = j * nx + i;
        // leave the solid out (alpha 0): walls and the space outside the channel show no field
        if (!mask[k]) continue;
        const c = paint(data[k]);
        if (!c) continue;
        px[4 * k] = c[0]; px[4 * k + 1] = c[1]; px[4 * k + 2] = c[2]; px[4 * k + 3] = c[3] ?? 255;
        filled[k] = 1;
      }
    }
    if (state.fluid.channel) bleed(px, filled, nx, ny);
    offCtx.putImageData(img, 0, 0);
  }

  /** Copies the colour of fluid grid points into their empty neighbours (two passes), so that the
   *  smoothed image does not fade to transparent along the walls: the clip to the fluid then cuts it
   *  exactly at the wall line. */
  function bleed(px, filled, nx, ny) {
    for (let pass = 0; pass < 2; pass++) {
      const was = filled.slice();
      for (let j = 0; j < ny; j++) for (let i = 0; i < nx; i++) {
        const k = j * nx + i;
        if (was[k]) continue;
        for (const [di, dj] of [[0, 1], [0, -1], [1, 0], [-1, 0]]) {
          const ii = i + di, jj = j + dj;
          if (ii < 0 || jj < 0 || ii >= nx || jj >= ny || !was[jj * nx + ii]) continue;
          const q = jj * nx + ii;
          for (let c = 0; c < 4; c++) px[4 * k + c] = px[4 * q + c];
          filled[k] = 1;
          break;
        }
      }
    }
  }

  /** Draws the offscreen field image over the grid's world rectangle, clipped to the fluid. */
  function blitField(f) {
    const [sx0, sy0] = toScreen(f.x0, f.y1);
    const [sx1, sy1] = toScreen(f.x1, f.y0);
    ctx.save();
    clipToFluid();
    ctx.imageSmoothingEnabled = true;
    // rows of the grid start at y0 (bottom): flip vertically
    ctx.translate(0, sy0 + sy1);
    ctx.scale(1, -1);
    const dx = (sx1 - sx0) / Math.max(1, f.nx - 1) / 2, dy = (sy1 - sy0) / Math.max(1, f.ny - 1) / 2;
    ctx.drawImage(off, sx0 - dx, sy0 - dy, sx1 - sx0 + 2 * dx, sy1 - sy0 + 2 * dy);
    ctx.restore();
  }

  function fluidPath() {
    const ch = state.fluid.channel;
    ctx.beginPath();
    ch.bottom.forEach(([x, y], i) => { const [sx, sy] = toScreen(x, y); i ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); });
    for (let i = ch.top.length - 1; i >= 0; i--) { const [sx, sy] = toScreen(ch.top[i][0], ch.top[i][1]); ctx.lineTo(sx, sy); }
    ctx.closePath();
  }
  /** Clips to the fluid: with the walls drawn (their hatched solid, drawn after the field, covers what
   *  the smoothed image spills into it) the channel's x-range is enough; without them, its outline. */
  function clipToFluid() {
    const ch = state.fluid.channel;
    if (!ch) return;
    if (state.overlays.walls) {
      const [ax, ay] = toScreen(ch.x0, ch.ymax), [bx, by] = toScreen(ch.x1, ch.ymin);
      ctx.beginPath(); ctx.rect(ax, ay, bx - ax, by - ay);
    } else fluidPath();
    ctx.clip();
  }

  function drawConcentration(f) {
    const s = state.scale;
    if (!s) return;
    putField(f, (c) => viridisFast(scalePosition(s, c)));
    blitField(f);
  }

  function drawVorticity(f) {
    let m = 0;
    for (const v of f.data) m = Math.max(m, Math.abs(v));
    state.vortMax = m;
    if (!(m > 0)) return;
    if (!(state.overlays.concentration && state.scale)) {
      // alone, a light red/blue tint shows the cells; over the concentration map only the arrows
      putField(f, (v) => { const t = v / m; const c = t > 0 ? VORT_POS : VORT_NEG; return [c[0], c[1], c[2], 60 * Math.abs(t)]; });
      blitField(f);
    }
    vortArrows(f, m);
  }

  function vortArrows(f, m) {
    // rotation-sense glyphs at the vortex cores (|omega| above 60% of its maximum, locally maximal)
    const { nx, ny, data } = f;
    ctx.save();
    ctx.lineWidth = 1.8 * dpr();
    const r = Math.min(0.2 * scale(), 18 * dpr());
    for (let j = 1; j < ny - 1; j++) for (let i = 1; i < nx - 1; i++) {
      const v = data[j * nx + i], a = Math.abs(v);
      if (a < 0.6 * m) continue;
      let peak = true;
      for (let dj = -1; dj <= 1 && peak; dj++) for (let di = -1; di <= 1; di++) if ((di || dj) && Math.abs(data[(j + dj) * nx + i + di]) > a) { peak = false; break; }
      if (!peak || !fluidMask(f)[j * nx + i]) continue;
      const [sx, sy] = toScreen(gridX(f, i), gridY(f, j));
      glyph(sx, sy, r, v > 0);
    }
    ctx.restore();
  }

  /** A circular arrow: counter-clockwise on screen (red) for omega > 0, clockwise (blue) otherwise. */
  function glyph(sx, sy, r, ccw) {
    const lw = ctx.lineWidth;
    ctx.strokeStyle = 'rgba(255,255,255,0.4)';
    ctx.lineWidth = lw + 2 * dpr();
    ctx.beginPath();
    ctx.arc(sx, sy, r, 0.3, TAU - 0.3, false);
    ctx.stroke();
    ctx.lineWidth = lw;
    ctx.strokeStyle = ctx.fillStyle = ccw ? VORT_POS_CSS : VORT_NEG_CSS;
    ctx.stroke();
    // the head at one end of the arc, pointing along the rotation (screen y points down: a world
    // counter-clockwise turn is clockwise in canvas angles)
    const ang = ccw ? 0.3 : TAU - 0.3;
    const hx = sx + r * Math.cos(ang), hy = sy + r * Math.sin(ang);
    const dir = ccw ? -1 : 1;
    const tx = -Math.sin(ang) * dir, ty = Math.cos(ang) * dir;
    const k = Math.max(4, Math.min(7, r * 0.6)) * (r > 8 ? 1 : 0.7);
    ctx.beginPath();
    ctx.moveTo(hx + tx * k, hy + ty * k);
    ctx.lineTo(hx - ty * k * 0.6, hy + tx * k * 0.6);
    ctx.lineTo(hx + ty * k * 0.6, hy - tx * k * 0.6);
    ctx.fill();
  }

  // ---- the frame ------------------------------------------------------------------------------------
  function draw(frame) {
    resize();
    let dt = 0;
    if (frame) {
      state.frame = frame;
      const snap = Boolean(state.needsFit);
      const t = now();
      dt = snap ? Infinity : Math.min(0.25, Math.max(0, (t - (state.drawnAt ?? t)) / 1000));
      state.drawnAt = t;
      updateCamera(frame, snap);
      state.needsFit = false;
      const c = centroid(frame.nodes);
      const last = state.trail[state.trail.length - 1];
      if (!last || Math.hypot(c[0] - last[0], c[1] - last[1]) > 0.002) state.trail.push(c);
      if (state.trail.length > 4000) state.trail.splice(0, state.trail.length - 4000);
    }
    const f = state.frame;
    ctx.fillStyle = BG;
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (!f) return;
    const o = state.overlays;
    const conc = o.concentration && f.concentration && f.sources.length ? f.concentration : null;
    if (conc) { updateScale(conc, dt); drawConcentration(conc); }
    drawGrid();
    if (o.walls) drawWalls();
    if (o.vorticity && f.vorticity) drawVorticity(f.vorticity); else state.vortMax = 0;
    if (o.trail) drawTrail(Boolean(conc));
    if (o.sources) drawSources(f);
    drawRobot(f);
    drawTargetArrow(f);
    drawScaleBar();
    drawLegends(Boolean(conc), o.vorticity && state.vortMax > 0);
  }

  function drawGrid() {
    // light unit grid (L = 1)
    const r = viewRect(2);
    if (r.x1 - r.x0 > 40) return;
    ctx.save();
    ctx.strokeStyle = 'rgba(0,0,0,0.06)';
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let x = Math.ceil(r.x0); x <= r.x1; x++) { const [sx] = toScreen(x, 0); ctx.moveTo(sx, 0); ctx.lineTo(sx, canvas.height); }
    for (let y = Math.ceil(r.y0); y <= r.y1; y++) { const [, sy] = toScreen(0, y); ctx.moveTo(0, sy); ctx.lineTo(canvas.width, sy); }
    ctx.stroke();
    ctx.restore();
  }

  let hatch = null;
  function hatchPattern() {
    if (hatch) return hatch;
    const t = document.createElement('canvas');
    const n = Math.round(8 * dpr());
    t.width = t.height = n;
    const g = t.getContext('2d');
    g.fillStyle = '#c9ccd1'; g.fillRect(0, 0, n, n);
    g.strokeStyle = '#a9aeb5'; g.lineWidth = Math.max(1, dpr());
    g.beginPath(); g.moveTo(0, n); g.lineTo(n, 0); g.moveTo(-n / 2, n / 2); g.lineTo(n / 2, -n / 2); g.moveTo(n / 2, 3 * n / 2); g.lineTo(3 * n / 2, n / 2); g.stroke();
    hatch = ctx.createPattern(t, 'repeat');
    return hatch;
  }

  function drawWalls() {
    const ch = state.fluid.channel;
    ctx.save();
    if (ch) {
      // the solid beyond each wall, hatched grey, over the walls' x-range
      const r = viewRect(2);
      const far = (r.y1 - r.y0) + (r.x1 - r.x0);
      ctx.fillStyle = hatchPattern();
      for (const [w, beyond] of [[ch.top, r.y1 + far], [ch.bottom, r.y0 - far]]) {
        ctx.beginPath();
        w.forEach(([x, y], i) => { const [sx, sy] = toScreen(x, y); i ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); });
        ctx.lineTo(...toScreen(w[w.length - 1][0], beyond));
        ctx.lineTo(...toScreen(w[0][0], beyond));
        ctx.closePath();
        ctx.fill();
      }
    }
    ctx.strokeStyle = '#3a3f47';
    ctx.lineWidth = Math.max(2, 0.02 * scale());
    ctx.lineCap = 'round';
    for (const w of state.walls) {
      ctx.beginPath();
      w.forEach(([x, y], i) => { const [sx, sy] = toScreen(x, y); i ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); });
      ctx.stroke();
    }
    ctx.restore();
  }

  function drawTrail(overField) {
    const t = state.trail;
    if (t.length < 2) return;
    ctx.save();
    ctx.strokeStyle = overField ? 'rgba(255,255,255,0.8)' : 'rgba(20,110,180,0.6)';
    ctx.lineWidth = 1.5 * dpr();
    ctx.setLineDash([4 * dpr(), 3 * dpr()]);
    ctx.beginPath();
    t.forEach(([x, y], i) => { const [sx, sy] = toScreen(x, y); i ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); });
    ctx.stroke();
    ctx.restore();
  }

  function drawSources(f) {
    ctx.save();
    for (let i = 0; i < f.sources.length; i += 3) {
      const [sx, sy] = toScreen(f.sources[i], f.sources[i + 1]);
      const target = i === 0;
      const r = (state.hover === i / 3 || state.dragging === i / 3 ? 9 : 7) * dpr();
      if (target && state.targetRadius) {
        ctx.strokeStyle = 'rgba(255,255,255,0.9)';
        ctx.lineWidth = 1.5 * dpr();
        ctx.setLineDash([3 * dpr(), 3 * dpr()]);
        ctx.beginPath(); ctx.arc(sx, sy, state.targetRadius * scale(), 0, TAU); ctx.stroke();
        ctx.strokeStyle = 'rgba(20,26,34,0.6)';
        ctx.lineDashOffset = 3 * dpr();
        ctx.stroke();
        ctx.setLineDash([]);
      }
      ctx.fillStyle = target ? '#d9412b' : '#8a8f98';
      ctx.strokeStyle = '#fff';
      ctx.lineWidth = 2 * dpr();
      ctx.beginPath(); ctx.arc(sx, sy, r, 0, TAU); ctx.fill(); ctx.stroke();
    }
    ctx.restore();
  }

  function robotPath(f, n) {
    ctx.beginPath();
    for (let i = 0; i < n; i++) { const [sx, sy] = toScreen(f.nodes[2 * i], f.nodes[2 * i + 1]); i ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); }
    if (ring()) ctx.closePath();
  }

  function drawRobot(f) {
    const n = f.nodes.length / 2;
    const w = Math.max(3 * dpr(), 0.024 * scale());
    ctx.save();
    ctx.lineJoin = 'round';
    ctx.lineCap = 'round';
    robotPath(f, n);
    if (ring()) { ctx.fillStyle = 'rgba(255,46,136,0.22)'; ctx.fill(); }
    // a dark outline under a bright core: visible on the light background and on every map colour
    ctx.strokeStyle = INK;
    ctx.lineWidth = w + 3 * dpr();
    ctx.stroke();
    ctx.strokeStyle = ROBOT;
    ctx.lineWidth = w;
    ctx.stroke();
    // hinges
    ctx.fillStyle = INK;
    const hr = Math.max(1.2 * dpr(), 0.3 * w);
    for (let i = ring() ? 0 : 1; i < (ring() ? n : n - 1); i++) {
      const [sx, sy] = toScreen(f.nodes[2 * i], f.nodes[2 * i + 1]);
      ctx.beginPath(); ctx.arc(sx, sy, hr, 0, TAU); ctx.fill();
    }
    if (!ring()) {
      // the front tip (the chain swims towards its last node): a white dot
      const [sx, sy] = toScreen(f.nodes[2 * n - 2], f.nodes[2 * n - 1]);
      ctx.fillStyle = '#fff'; ctx.strokeStyle = INK; ctx.lineWidth = 1.5 * dpr();
      ctx.beginPath(); ctx.arc(sx, sy, Math.max(3 * dpr(), 0.7 * w), 0, TAU); ctx.fill(); ctx.stroke();
    }
    ctx.restore();
  }

  /** An arrow at the edge pointing to the target when it is off screen, with its distance. */
  function drawTargetArrow(f) {
    if (!state.overlays.sources || f.sources.length < 3) return;
    const [sx, sy] = toScreen(f.sources[0], f.sources[1]);
    const ins = insets();
    if (sx >= 0 && sx <= canvas.width && sy >= 0 && sy <= canvas.height) return;
    const cx = canvas.width / 2, cy = canvas.height / 2;
    const dx = sx - cx, dy = sy - cy;
    const k = Math.min((canvas.width / 2 - ins.r - 10 * dpr()) / Math.abs(dx || 1e-9), (canvas.height / 2 - Math.max(ins.t, ins.b) - 4 * dpr()) / Math.abs(dy || 1e-9));
    const ax = cx + dx * k, ay = cy + dy * k, ang = Math.atan2(dy, dx);
    const s = 9 * dpr();
    ctx.save();
    ctx.translate(ax, ay);
    ctx.rotate(ang);
    ctx.fillStyle = '#d9412b'; ctx.strokeStyle = '#fff'; ctx.lineWidth = 1.5 * dpr();
    ctx.beginPath(); ctx.moveTo(s, 0); ctx.lineTo(-s, 0.7 * s); ctx.lineTo(-s, -0.7 * s); ctx.closePath(); ctx.fill(); ctx.stroke();
    ctx.restore();
    const d = f.metrics?.distance_to_target;
    if (d != null) {
      ctx.save();
      ctx.font = `${11 * dpr()}px system-ui, sans-serif`;
      ctx.fillStyle = INK;
      ctx.textAlign = ax > cx ? 'right' : 'left';
      ctx.fillText(`target ${d.toFixed(1)} L`, ax - Math.cos(ang) * 14 * dpr(), ay - Math.sin(ang) * 14 * dpr() + 4 * dpr());
      ctx.restore();
    }
  }

  function drawScaleBar() {
    const d = dpr();
    const k = scale();
    const len = scaleBarLength(k, 160 * d);
    const s = len * k;
    const x = 16 * d, y = canvas.height - (options.scaleBarBottom ?? 16) * d;
    ctx.save();
    ctx.font = `${12 * d}px system-ui, sans-serif`;
    const label = `${len} L`;
    const tw = ctx.measureText(label).width;
    ctx.fillStyle = 'rgba(255,255,255,0.8)';
    ctx.fillRect(x - 6 * d, y - 20 * d, Math.max(s, tw) + 12 * d, 27 * d);
    ctx.strokeStyle = INK; ctx.fillStyle = INK;
    ctx.lineWidth = 2 * d;
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + s, y); ctx.moveTo(x, y - 4 * d); ctx.lineTo(x, y + 4 * d); ctx.moveTo(x + s, y - 4 * d); ctx.lineTo(x + s, y + 4 * d); ctx.stroke();
    ctx.textAlign = 'center';
    ctx.fillText(label, x + s / 2, y - 7 * d);
    ctx.restore();
  }

  // ---- legends (top right): colour bar, vorticity -------------------------------------------------
  const LEGEND_W = 270;
  const COLOURBAR_H = 58, VORT_H = 56;
  let legendsShown = { conc: false, vort: false };
  const legendBoxes = { colourBar: null, concentrationLabel: null, vorticity: null };
  function legendHeight() {
    const h = (legendsShown.conc ? COLOURBAR_H + 6 : 0) + (legendsShown.vort ? VORT_H + 6 : 0);
    return h * dpr();
  }

  /** What the colour bar says the map shows, with units (docs/model.md: C = sum Q/(4 pi r); the channel's
   *  grid solve holds C = 1 on the source patch). */
  function concentrationTitle(s) {
    const what = state.gridField ? 'concentration C / C\u2080 (C\u2080 = 1 on the source patch)' : 'concentration C [Q/L], Q = target strength';
    const range = `${Math.round(SCALE_PERCENTILES[0] * 100)}\u2013${Math.round(SCALE_PERCENTILES[1] * 100)}th percentile of the view`;
    const how = { log: `log scale, ${range}`, linear: `linear scale, ${range}`, rank: `by rank: equal areas per colour, ${range}` }[s.kind];
    return { what, how };
  }

  function panel(x, y, w, h) {
    ctx.fillStyle = 'rgba(255,255,255,0.86)';
    ctx.strokeStyle = 'rgba(0,0,0,0.12)';
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.rect(x, y, w, h);
    ctx.fill(); ctx.stroke();
  }

  function drawLegends(conc, vort) {
    legendsShown = { conc: conc && Boolean(state.scale), vort: Boolean(vort) };
    legendBoxes.colourBar = legendBoxes.concentrationLabel = legendBoxes.vorticity = null;
    const d = dpr();
    const w = LEGEND_W * d;
    const x = canvas.width - w - 8 * d;
    let y = 8 * d;
    ctx.save();
    ctx.textBaseline = 'alphabetic';
    if (legendsShown.conc) { colourBar(x, y, w); y += (COLOURBAR_H + 6) * d; }
    if (legendsShown.vort) vortLegend(x, y, w);
    ctx.restore();
  }

  function colourBar(x, y, w) {
    const d = dpr(), s = state.scale;
    panel(x, y, w, COLOURBAR_H * d);
    const { what, how } = concentrationTitle(s);
    ctx.fillStyle = INK;
    ctx.font = `${11 * d}px system-ui, sans-serif`;
    ctx.fillText(what, x + 8 * d, y + 14 * d, w - 16 * d);
    const bx = x + 10 * d, bw = w - 20 * d, by = y + 19 * d, bh = 10 * d;
    const g = ctx.createLinearGradient(bx, 0, bx + bw, 0);
    for (let i = 0; i <= 16; i++) { const c = viridis(i / 16); g.addColorStop(i / 16, `rgb(${c.map(Math.round).join(',')})`); }
    ctx.fillStyle = g;
    ctx.fillRect(bx, by, bw, bh);
    legendBoxes.colourBar = [bx, by, bw, bh];
    legendBoxes.concentrationLabel = `${what}; ${how}`;
    ctx.strokeStyle = 'rgba(0,0,0,0.35)';
    ctx.strokeRect(bx, by, bw, bh);
    ctx.fillStyle = INK;
    ctx.font = `${10 * d}px system-ui, sans-serif`;
    ctx.textAlign = 'center';
    let lastX = -Infinity;
    for (const v of scaleTicks(s)) {
      const tx = bx + bw * scalePosition(s, v);
      if (tx - lastX < 28 * d) continue;
      lastX = tx;
      ctx.fillRect(tx - 0.5 * d, by + bh, 1 * d, 3 * d);
      ctx.fillText(formatValue(v), tx, by + bh + 12 * d);
    }
    ctx.textAlign = 'left';
    ctx.fillStyle = '#5a636e';
    ctx.font = `${9.5 * d}px system-ui, sans-serif`;
    ctx.fillText(how, x + 8 * d, y + (COLOURBAR_H - 4) * d, w - 16 * d);
  }

  function vortLegend(x, y, w) {
    const d = dpr(), m = state.vortMax;
    panel(x, y, w, VORT_H * d);
    legendBoxes.vorticity = [x, y, w, VORT_H * d];
    ctx.fillStyle = INK;
    ctx.font = `${11 * d}px system-ui, sans-serif`;
    ctx.fillText(`background vorticity \u03c9, max |\u03c9| = ${formatValue(m)} /T`, x + 8 * d, y + 14 * d, w - 16 * d);
    const r = 7 * d;
    ctx.lineWidth = 2 * d;
    glyph(x + 16 * d, y + 31 * d, r, true);
    glyph(x + 16 * d + w / 2, y + 31 * d, r, false);
    ctx.font = `${10 * d}px system-ui, sans-serif`;
    ctx.fillStyle = INK;
    ctx.fillText('\u03c9 > 0: counter-clockwise', x + 28 * d, y + 35 * d, w / 2 - 30 * d);
    ctx.fillText('\u03c9 < 0: clockwise', x + 28 * d + w / 2, y + 35 * d, w / 2 - 30 * d);
    ctx.fillStyle = '#5a636e';
    ctx.font = `${9.5 * d}px system-ui, sans-serif`;
    ctx.fillText('arrows at the vortex cores; T = 1/\u03a9\u0302, the time unit', x + 8 * d, y + (VORT_H - 5) * d, w - 16 * d);
  }

  // ---- what a test (or a screenshot reader) needs to know -----------------------------------------
  /**
   * The view as drawn: canvas size (device pixels) and `dpr`, the view rectangle, the robot's nodes in
   * canvas pixels and whether they are all inside the canvas, the target's pixel, the camera mode, the
   * colour scale, a few canvas pixels known to lie in the solid and in the fluid (where the sampled
   * field covers the view; `uncovered` counts the others) and where the legends are.
   */
  function inspect() {
    const f = state.frame;
    const W = canvas.width, H = canvas.height;
    const robot = [];
    if (f) for (let i = 0; i < f.nodes.length; i += 2) robot.push(toScreen(f.nodes[i], f.nodes[i + 1]));
    const inside = robot.length > 0 && robot.every(([x, y]) => x >= 0 && x <= W && y >= 0 && y <= H);
    const solid = [], fluid = [];
    const rb = f ? bbox(f.nodes) : null;
    const field = f?.concentration ?? null; // the grid drawn (the worker samples the view plus a margin)
    let uncovered = 0;
    const top = legendHeight() + 12 * dpr(), bottom = H - ((options.scaleBarBottom ?? 16) + 30) * dpr();
    for (let j = 0; j < 24; j++) for (let i = 0; i < 40; i++) {
      const px = (i + 0.5) * W / 40, py = (j + 0.5) * H / 24;
      if (py < top || py > bottom) continue; // leave the legends and the scale bar out
      const [x, y] = toWorld(px, py);
      if (rb && x > rb[0] - 0.3 && x < rb[2] + 0.3 && y > rb[1] - 0.3 && y < rb[3] + 0.3) continue; // not on the robot
      if (field && (x < field.x0 || x > field.x1 || y < field.y0 || y > field.y1)) { uncovered++; continue; }
      const e = state.fluid.channel ? 0.06 : 0; // keep off the wall lines
      if ([y - e, y, y + e].every((yy) => state.fluid.solid(x, yy))) solid.push([px, py]);
      else if ([y - e, y, y + e].every((yy) => state.fluid.contains(x, yy))) fluid.push([px, py]);
    }
    return {
      width: W, height: H, dpr: dpr(),
      view: viewRect(2),
      robot, robotInside: inside,
      target: f && f.sources.length >= 3 ? toScreen(f.sources[0], f.sources[1]) : null,
      camera: state.camera.mode,
      scale: state.scale && { ...state.scale },
      channel: Boolean(state.fluid.channel),
      solid, fluid, uncovered,
      legends: { ...legendBoxes },
      robotRgb: ROBOT_RGB,
    };
  }

  /** Index of the source under the canvas pixel (css px), or -1. */
  function sourceAt(cssX, cssY) {
    const f = state.frame;
    if (!f) return -1;
    const px = cssX * dpr(), py = cssY * dpr();
    for (let i = 0; i < f.sources.length; i += 3) {
      const [sx, sy] = toScreen(f.sources[i], f.sources[i + 1]);
      if (Math.hypot(sx - px, sy - py) < 14 * dpr()) return i / 3;
    }
    return -1;
  }

  /** Makes the sources draggable; `onMove(index, x, y, strength)` is called while dragging. */
  function enableDrag(onMove) {
    const pos = (e) => { const r = canvas.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };
    canvas.addEventListener('pointerdown', (e) => {
      const i = sourceAt(...pos(e));
      if (i < 0) return;
      state.dragging = i;
      canvas.setPointerCapture(e.pointerId);
      e.preventDefault();
    });
    canvas.addEventListener('pointermove', (e) => {
      const [cx, cy] = pos(e);
      if (state.dragging < 0) {
        const h = sourceAt(cx, cy);
        if (h !== state.hover) { state.hover = h; canvas.style.cursor = h >= 0 ? 'grab' : ''; }
        return;
      }
      const [x, y] = toWorld(cx * dpr(), cy * dpr());
      const f = state.frame;
      const i = state.dragging;
      f.sources[3 * i] = x; f.sources[3 * i + 1] = y;
      onMove(i, x, y, f.sources[3 * i + 2]);
      draw();
    });
    const up = () => { state.dragging = -1; };
    canvas.addEventListener('pointerup', up);
    canvas.addEventListener('pointercancel', up);
  }

  return { draw, reset, viewRect, fieldRequest, state, enableDrag, toWorld, toScreen, resize, inspect };
}

