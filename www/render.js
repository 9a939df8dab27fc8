// The chemoswim canvas renderer: concentration heat map, vorticity, walls, trail, sources and robot.
// Pure drawing: it takes the frames posted by the worker and never touches the simulation.

const TAU = Math.PI * 2;

// Perceptually ordered maps (sampled from matplotlib's "magma"-like ramp and a blue-white-red map).
// low concentration fades into the background, high concentration is dark red
const HEAT = [[251, 251, 248], [254, 236, 190], [253, 196, 120], [245, 140, 80], [220, 80, 60], [160, 30, 55], [90, 10, 50]];
function ramp(stops, t) {
  t = Math.min(1, Math.max(0, t)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(t));
  const f = t - i;
  const a = stops[i], b = stops[i + 1];
  return [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f];
}

export function createRenderer(canvas, options = {}) {
  const ctx = canvas.getContext('2d');
  const off = document.createElement('canvas');
  const offCtx = off.getContext('2d');
  const state = {
    overlays: { concentration: true, vorticity: true, walls: true, trail: true, sources: true, ...(options.overlays ?? {}) },
    center: [0, 0],
    width: 4, // world units across the canvas
    target: null, // camera target {center, width}
    trail: [],
    walls: [],
    frame: null,
    topology: 'flagellar',
    targetRadius: null,
    hover: -1,
    dragging: -1,
  };
  const dpr = () => (typeof devicePixelRatio === 'number' ? devicePixelRatio : 1);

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
   *  pan before the next request), or null when the last one still covers the view. */
  function fieldRequest(nx = 96, force = false) {
    const r = viewRect(nx);
    const mx = 0.25 * (r.x1 - r.x0), my = 0.25 * (r.y1 - r.y0);
    const v = { x0: r.x0 - mx, x1: r.x1 + mx, y0: r.y0 - my, y1: r.y1 + my, nx: Math.round(r.nx * 1.5), ny: Math.round(r.ny * 1.5) };
    const l = lastField;
    if (!force && l && Math.abs(v.x0 - l.x0) + Math.abs(v.y0 - l.y0) < 0.12 * (v.x1 - v.x0) && v.nx === l.nx && v.ny === l.ny && Math.abs(v.x1 - v.x0 - (l.x1 - l.x0)) < 1e-9) return null;
    lastField = v;
    return { ...v, concentration: state.overlays.concentration, vorticity: state.overlays.vorticity };
  }

  function centroidOf(nodes) {
    let x = 0, y = 0;
    const n = nodes.length / 2;
    for (let i = 0; i < n; i++) { x += nodes[2 * i]; y += nodes[2 * i + 1]; }
    return [x / n, y / n];
  }

  /** Frames the scene: the robot, the sources and the walls, with a margin. */
  function fit(frame, walls = []) {
    resize();
    const pts = [];
    for (let i = 0; i < frame.nodes.length; i += 2) pts.push([frame.nodes[i], frame.nodes[i + 1]]);
    for (let i = 0; i < frame.sources.length; i += 3) pts.push([frame.sources[i], frame.sources[i + 1]]);
    for (const w of walls) for (const p of w) pts.push(p);
    let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
    for (const [x, y] of pts) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
    const aspect = canvas.height / canvas.width || 0.6;
    const w = Math.max(3, x1 - x0 + 1.5, (y1 - y0 + 1.5) / aspect);
    state.center = [(x0 + x1) / 2, (y0 + y1) / 2];
    state.width = w;
  }

  function reset(scene) {
    state.trail = [];
    state.walls = scene?.walls ?? [];
    state.topology = scene?.config?.robot?.topology ?? scene?.config?.robot ?? 'flagellar';
    if (typeof state.topology !== 'string') state.topology = 'flagellar';
    state.targetRadius = scene?.config?.success_radius ?? scene?.config?.target_radius ?? null;
    state.frame = null;
    state.needsFit = true;
    lastField = null;
  }

  function follow(frame) {
    // keep the robot inside the middle 70% of the view, panning smoothly
    const c = centroidOf(frame.nodes);
    const h = state.width * canvas.height / canvas.width;
    const dx = c[0] - state.center[0], dy = c[1] - state.center[1];
    const mx = 0.35 * state.width, my = 0.35 * h;
    if (Math.abs(dx) > mx) state.center[0] += (dx - Math.sign(dx) * mx) * 0.2;
    if (Math.abs(dy) > my) state.center[1] += (dy - Math.sign(dy) * my) * 0.2;
  }

  function drawField(f, map) {
    if (!f) return;
    const { nx, ny, data } = f;
    if (off.width !== nx || off.height !== ny) { off.width = nx; off.height = ny; }
    const img = offCtx.createImageData(nx, ny);
    const px = img.data;
    map(data, px, nx, ny);
    offCtx.putImageData(img, 0, 0);
    const [sx0, sy0] = toScreen(f.x0, f.y1);
    const [sx1, sy1] = toScreen(f.x1, f.y0);
    ctx.save();
    ctx.imageSmoothingEnabled = true;
    // rows of the grid start at y0 (bottom): flip vertically
    ctx.translate(0, sy0 + sy1);
    ctx.scale(1, -1);
    const dx = (sx1 - sx0) / (nx - 1) / 2, dy = (sy1 - sy0) / (ny - 1) / 2;
    ctx.drawImage(off, sx0 - dx, sy0 - dy, sx1 - sx0 + 2 * dx, sy1 - sy0 + 2 * dy);
    ctx.restore();
  }

  function heatMap(data, px) {
    let lo = Infinity, hi = -Infinity;
    for (const v of data) { if (v > 0) { const l = Math.log(v); lo = Math.min(lo, l); hi = Math.max(hi, l); } }
    if (!(hi > lo)) { lo = hi - 1; }
    hi = Math.min(hi, lo + 3); // the field is singular at the source: clip the top
    for (let i = 0; i < data.length; i++) {
      const t = data[i] > 0 ? (Math.log(data[i]) - lo) / (hi - lo) : 0;
      const [r, g, b] = ramp(HEAT, t);
      px[4 * i] = r; px[4 * i + 1] = g; px[4 * i + 2] = b; px[4 * i + 3] = 255;
    }
  }

  function vortMap(data, px) {
    let m = 0;
    for (const v of data) m = Math.max(m, Math.abs(v));
    if (m === 0) return;
    for (let i = 0; i < data.length; i++) {
      const t = data[i] / m;
      const a = Math.abs(t);
      px[4 * i] = t > 0 ? 200 : 40; px[4 * i + 1] = 60; px[4 * i + 2] = t > 0 ? 40 : 200; px[4 * i + 3] = 70 * a;
    }
  }

  function vortArrows(f) {
    // rotation-sense glyphs at the vortex cores (|omega| above 60% of its maximum, locally maximal)
    const { nx, ny, data } = f;
    let m = 0;
    for (const v of data) m = Math.max(m, Math.abs(v));
    if (m === 0) return;
    ctx.save();
    ctx.lineWidth = 1.5 * dpr();
    const r = 0.18 * scale();
    for (let j = 1; j < ny - 1; j++) for (let i = 1; i < nx - 1; i++) {
      const v = data[j * nx + i], a = Math.abs(v);
      if (a < 0.6 * m) continue;
      let peak = true;
      for (let dj = -1; dj <= 1 && peak; dj++) for (let di = -1; di <= 1; di++) if ((di || dj) && Math.abs(data[(j + dj) * nx + i + di]) > a) { peak = false; break; }
      if (!peak) continue;
      const x = f.x0 + (f.x1 - f.x0) * i / (nx - 1), y = f.y0 + (f.y1 - f.y0) * j / (ny - 1);
      const [sx, sy] = toScreen(x, y);
      const ccw = v > 0;
      ctx.strokeStyle = ctx.fillStyle = ccw ? 'rgba(150,40,30,0.75)' : 'rgba(30,50,150,0.75)';
      ctx.beginPath();
      ctx.arc(sx, sy, r, 0.3, TAU - 0.3, false);
      ctx.stroke();
      // arrow head at the end of the arc, pointing along the rotation (screen y is flipped)
      const ang = ccw ? 0.3 : TAU - 0.3;
      const hx = sx + r * Math.cos(ang), hy = sy + r * Math.sin(ang);
      const dir = ccw ? -1 : 1; // ccw in world = cw on screen
      const tx = -Math.sin(ang) * dir, ty = Math.cos(ang) * dir;
      const k = 6 * dpr();
      ctx.beginPath();
      ctx.moveTo(hx + tx * k, hy + ty * k);
      ctx.lineTo(hx - ty * k * 0.6, hy + tx * k * 0.6);
      ctx.lineTo(hx + ty * k * 0.6, hy - tx * k * 0.6);
      ctx.fill();
    }
    ctx.restore();
  }

  function draw(frame) {
    resize();
    if (frame) {
      state.frame = frame;
      if (state.needsFit) { fit(frame, state.walls); state.needsFit = false; }
      const c = centroidOf(frame.nodes);
      const last = state.trail[state.trail.length - 1];
      if (!last || Math.hypot(c[0] - last[0], c[1] - last[1]) > 0.002) state.trail.push(c);
      if (state.trail.length > 4000) state.trail.splice(0, state.trail.length - 4000);
      follow(frame);
    }
    const f = state.frame;
    ctx.fillStyle = '#fbfbf8';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (!f) return;
    const o = state.overlays;
    if (o.concentration && f.concentration && f.sources.length) drawField(f.concentration, heatMap);
    if (o.vorticity && f.vorticity) { drawField(f.vorticity, vortMap); vortArrows(f.vorticity); }
    drawGrid();
    if (o.walls) drawWalls();
    if (o.trail) drawTrail();
    if (o.sources) drawSources(f);
    drawRobot(f);
    drawScale();
  }

  function drawGrid() {
    // light unit grid (L = 1)
    const r = viewRect(2);
    ctx.save();
    ctx.strokeStyle = 'rgba(0,0,0,0.06)';
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let x = Math.ceil(r.x0); x <= r.x1; x++) { const [sx] = toScreen(x, 0); ctx.moveTo(sx, 0); ctx.lineTo(sx, canvas.height); }
    for (let y = Math.ceil(r.y0); y <= r.y1; y++) { const [, sy] = toScreen(0, y); ctx.moveTo(0, sy); ctx.lineTo(canvas.width, sy); }
    ctx.stroke();
    ctx.restore();
  }

  function drawWalls() {
    ctx.save();
    ctx.strokeStyle = '#3a3f47';
    ctx.lineWidth = Math.max(2, 0.03 * scale());
    ctx.lineCap = 'round';
    for (const w of state.walls) {
      ctx.beginPath();
      w.forEach(([x, y], i) => { const [sx, sy] = toScreen(x, y); i ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); });
      ctx.stroke();
    }
    ctx.restore();
  }

  function drawTrail() {
    const t = state.trail;
    if (t.length < 2) return;
    ctx.save();
    ctx.strokeStyle = 'rgba(20,110,180,0.55)';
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
        ctx.strokeStyle = 'rgba(200,60,40,0.5)';
        ctx.setLineDash([3 * dpr(), 3 * dpr()]);
        ctx.beginPath(); ctx.arc(sx, sy, state.targetRadius * scale(), 0, TAU); ctx.stroke();
        ctx.setLineDash([]);
      }
      ctx.fillStyle = target ? '#d9412b' : '#8a8f98';
      ctx.strokeStyle = '#fff';
      ctx.lineWidth = 2 * dpr();
      ctx.beginPath(); ctx.arc(sx, sy, r, 0, TAU); ctx.fill(); ctx.stroke();
    }
    ctx.restore();
  }

  function drawRobot(f) {
    const n = f.nodes.length / 2;
    const ring = state.topology === 'ameboid';
    ctx.save();
    ctx.lineJoin = 'round';
    ctx.lineCap = 'round';
    ctx.strokeStyle = '#1d2733';
    ctx.lineWidth = Math.max(2.5, 0.022 * scale());
    ctx.beginPath();
    for (let i = 0; i < n; i++) { const [sx, sy] = toScreen(f.nodes[2 * i], f.nodes[2 * i + 1]); i ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); }
    if (ring) ctx.closePath();
    if (ring) { ctx.fillStyle = 'rgba(29,39,51,0.08)'; ctx.fill(); }
    ctx.stroke();
    // hinges
    ctx.fillStyle = '#f2b134';
    const hr = Math.max(1.5, 0.008 * scale());
    for (let i = ring ? 0 : 1; i < (ring ? n : n - 1); i++) {
      const [sx, sy] = toScreen(f.nodes[2 * i], f.nodes[2 * i + 1]);
      ctx.beginPath(); ctx.arc(sx, sy, hr, 0, TAU); ctx.fill();
    }
    if (!ring) {
      // the front tip (the chain swims towards its last node)
      const [sx, sy] = toScreen(f.nodes[2 * n - 2], f.nodes[2 * n - 1]);
      ctx.fillStyle = '#d9412b';
      ctx.beginPath(); ctx.arc(sx, sy, hr * 1.8, 0, TAU); ctx.fill();
    }
    ctx.restore();
  }

  function drawScale() {
    const s = scale();
    const x = 16 * dpr(), y = canvas.height - (options.scaleBarBottom ?? 16) * dpr();
    ctx.save();
    ctx.strokeStyle = '#333'; ctx.fillStyle = '#333';
    ctx.lineWidth = 2 * dpr();
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + s, y); ctx.moveTo(x, y - 4 * dpr()); ctx.lineTo(x, y + 4 * dpr()); ctx.moveTo(x + s, y - 4 * dpr()); ctx.lineTo(x + s, y + 4 * dpr()); ctx.stroke();
    ctx.font = `${12 * dpr()}px system-ui, sans-serif`;
    ctx.fillText('L', x + s / 2 - 3 * dpr(), y - 6 * dpr());
    ctx.restore();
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

  return { draw, reset, viewRect, fieldRequest, state, enableDrag, toWorld, toScreen, resize };
}
