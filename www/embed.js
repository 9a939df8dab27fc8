// <chemoswim-demo scene="S4" autoplay controls></chemoswim-demo>
// A self-contained custom element: shadow DOM, its own canvas and its own simulation worker.
// One script tag, from any origin (served with CORS):
//   <script type="module" src="https://…/chemoswim/www/embed.js"></script>
// Attributes: scene, autoplay, controls, speed ("realtime", the default: one time unit per second;
// "max"; or control steps per second), wasm (URL of a chemoswim_bg.wasm to use instead of the inlined
// one), policies (base URL of the pretrained policies' <name>.json instead of the package's modules).
// It runs only while on screen and while the tab is visible; with prefers-reduced-motion it does not
// autoplay (a still frame and a play button). A failed load shows a message and fires `error`.
// It needs no inline script or style: a page's CSP needs only `script-src <its origin>
// 'wasm-unsafe-eval'` and `worker-src blob:` (docs/web.md).
import { createClient } from './sdk/client.js';
import { createRenderer } from './render.js';

const CSS = `
:host { display: block; position: relative; font: 13px system-ui, sans-serif; color: #1d2733; aspect-ratio: 16 / 9; min-height: 160px; background: #fbfbf8; border: 1px solid #e2e2dc; border-radius: 8px; overflow: hidden; contain: content; }
canvas { position: absolute; inset: 0; width: 100%; height: 100%; display: block; touch-action: none; }
.bar { position: absolute; left: 0; right: 0; bottom: 0; display: flex; gap: .5rem; align-items: center; padding: .3rem .5rem; background: rgba(255,255,255,.85); border-top: 1px solid #e2e2dc; font-variant-numeric: tabular-nums; }
[hidden] { display: none !important; }
button { font: inherit; padding: .15rem .6rem; border: 1px solid #c9ccd1; border-radius: 5px; background: #fff; cursor: pointer; }
.title { position: absolute; left: .5rem; top: .35rem; background: rgba(255,255,255,.8); padding: 0 .35rem; border-radius: 4px; }
.title b { color: #1468b4; }
.info { margin-left: auto; color: #66707c; }
.start { position: absolute; left: 50%; top: 50%; transform: translate(-50%, -50%); font-size: 1.6rem; padding: .4rem 1.1rem; border-radius: 999px; background: rgba(255,255,255,.92); box-shadow: 0 1px 4px rgba(0,0,0,.2); }
.msg { position: absolute; left: 1rem; right: 1rem; top: 50%; transform: translateY(-50%); padding: .6rem .8rem; border: 1px solid #e8b4aa; border-radius: 6px; background: #fff4f1; color: #a3271a; text-align: center; overflow-wrap: anywhere; }
`;

let sheet = null;
function styles(root) {
  // a constructed stylesheet is not subject to CSP's style-src (no 'unsafe-inline' needed)
  if ('adoptedStyleSheets' in root && typeof CSSStyleSheet === 'function' && 'replaceSync' in CSSStyleSheet.prototype) {
    if (!sheet) { sheet = new CSSStyleSheet(); sheet.replaceSync(CSS); }
    root.adoptedStyleSheets = [sheet];
  } else {
    const s = document.createElement('style');
    s.textContent = CSS;
    root.prepend(s);
  }
}

const reducedMotion = () => typeof matchMedia === 'function' && matchMedia('(prefers-reduced-motion: reduce)').matches;

export class ChemoswimDemo extends HTMLElement {
  static observedAttributes = ['scene', 'controls', 'autoplay', 'speed'];
  #client = null;
  #renderer = null;
  #raf = 0;
  #latest = null;
  #root;
  #playing = false; // play() was asked for (autoplay or the user)
  #applied = false; // what the worker was last told: running or paused
  #visible = typeof IntersectionObserver === 'undefined';
  #observer = null;
  #dt = 0.2;
  #loaded = false;
  #failed = null;
  #sync = Promise.resolve();
  #onVisibility = () => this.#update();

  constructor() {
    super();
    this.#root = this.attachShadow({ mode: 'open' });
    this.#root.innerHTML = `<canvas part="canvas"></canvas><div class="title" part="title"></div>
      <button class="start" part="start" hidden aria-label="play">▶</button>
      <div class="msg" part="message" role="alert" hidden></div>
      <div class="bar" part="controls"><button class="play" aria-label="play">▶</button><button class="step">step</button><span class="info"></span></div>`;
    styles(this.#root);
  }

  /** The worker client of this element (null while disconnected). */
  get client() { return this.#client; }
  /** Whether the simulation is advancing now: playing, on screen and the tab visible. */
  get running() { return this.#applied; }
  /** Whether play() is in effect (also while suspended off-screen or in a hidden tab). */
  get playing() { return this.#playing; }

  connectedCallback() {
    const $ = (s) => this.#root.querySelector(s);
    this.#failed = null;
    this.#loaded = false;
    this.#applied = false;
    $('.msg').hidden = true;
    this.#renderer = createRenderer($('canvas'), { scaleBarBottom: 44 });
    this.#client = createClient({ wasm: this.getAttribute('wasm') ?? undefined, policies: this.getAttribute('policies') ?? undefined });
    this.#client.addEventListener('frame', (e) => { this.#latest = e.detail; });
    this.#client.addEventListener('crash', () => this.#info('restarting after a crash…', true));
    this.#client.addEventListener('error', (e) => this.#fail(new Error(e.detail.message), e.detail.fatal));
    $('.play').onclick = () => this.toggle();
    $('.start').onclick = () => this.play();
    $('.step').onclick = async () => { await this.pause(); await this.#client?.step(1); };
    this.#renderer.enableDrag((i, x, y, s) => this.#client?.setSource(i, x, y, s).catch(() => {}));
    this.#syncControls();
    if (typeof IntersectionObserver === 'function') {
      this.#observer = new IntersectionObserver((entries) => { this.#visible = entries[entries.length - 1].isIntersecting; this.#update(); });
      this.#observer.observe(this);
    }
    document.addEventListener('visibilitychange', this.#onVisibility);
    const loop = () => {
      if (this.#latest) {
        const f = this.#latest;
        this.#latest = null;
        this.#renderer.draw(f);
        const v = this.#renderer.fieldRequest(64);
        if (v) this.#client?.setView(v).catch(() => {});
        const m = f.metrics;
        this.#info(`t ${m.time.toFixed(1)} · speed ${m.speed.toFixed(4)}${m.distance_to_target == null ? '' : ` · distance ${m.distance_to_target.toFixed(3)}`}`);
      }
      this.#raf = requestAnimationFrame(loop);
    };
    this.#raf = requestAnimationFrame(loop);
    this.load(this.getAttribute('scene') ?? 'S1');
  }

  disconnectedCallback() {
    cancelAnimationFrame(this.#raf);
    this.#observer?.disconnect();
    this.#observer = null;
    document.removeEventListener('visibilitychange', this.#onVisibility);
    this.#client?.close();
    this.#client = null;
    this.#applied = false;
  }

  attributeChangedCallback(name, old, value) {
    if (!this.#client || old === value) return;
    if (name === 'scene') this.load(value ?? 'S1');
    if (name === 'controls') this.#syncControls();
    if (name === 'speed' && this.#applied) this.#client.setSpeed(this.#rate()).catch(() => {});
  }

  /** Control steps per second: `speed` as a number, Infinity for "max", 1/dt (real time) otherwise. */
  #rate() {
    const s = this.getAttribute('speed') ?? 'realtime';
    if (s === 'max') return Infinity;
    return Number(s) > 0 ? Number(s) : 1 / this.#dt;
  }

  #syncControls() {
    this.#root.querySelector('.bar').hidden = !this.hasAttribute('controls');
    this.#syncButtons();
  }

  #syncButtons() {
    const play = this.#root.querySelector('.play');
    play.textContent = this.#playing ? '❚❚' : '▶';
    play.setAttribute('aria-label', this.#playing ? 'pause' : 'play');
    // a still frame gets a play button when nothing else would start it
    this.#root.querySelector('.start').hidden = !(this.#loaded && !this.#failed && !this.#playing && (reducedMotion() || !this.hasAttribute('controls')));
  }

  #info(text, error = false) {
    const el = this.#root.querySelector('.info');
    el.textContent = text;
    el.style.color = error ? '#d9412b' : '';
  }

  #fail(error, fatal = true) {
    if (fatal) {
      if (this.#failed) return;
      this.#failed = error;
    }
    const msg = this.#root.querySelector('.msg');
    msg.textContent = error.message;
    msg.hidden = false;
    this.#syncButtons();
    this.dispatchEvent(new CustomEvent('error', { detail: error }));
  }

  /** Tells the worker to run or pause when playing/visibility changed (one request at a time). */
  #update() {
    this.#sync = this.#sync.then(async () => {
      const client = this.#client;
      const want = this.#playing && this.#loaded && this.#visible && !document.hidden && !this.#failed;
      if (!client || want === this.#applied) return;
      this.#applied = want;
      try {
        if (want) await client.run({ stepsPerSecond: this.#rate() });
        else await client.pause();
      } catch { /* reported through the client's error event */ }
    });
    return this.#sync;
  }

  /** Loads a scene (a preset name or movie id S1..S13); plays it if `autoplay` (and motion is not reduced). */
  async load(scene) {
    const client = this.#client;
    if (!client) return;
    try {
      this.#loaded = false;
      const r = await client.load(scene);
      if (client !== this.#client) return;
      this.#dt = r.config?.dt > 0 ? r.config.dt : 0.2;
      this.#renderer.reset(r);
      await client.setView(this.#renderer.fieldRequest(64, true));
      const title = this.#root.querySelector('.title');
      title.replaceChildren();
      if (r.preset) { const b = document.createElement('b'); b.textContent = r.preset.movie; title.append(b, ' '); }
      title.append(r.preset?.title ?? 'custom scene');
      this.#loaded = true;
      this.#root.querySelector('.msg').hidden = true;
      this.#applied = false; // a loaded scene starts paused in the worker's eyes: tell it again
      await client.pause();
      if (this.hasAttribute('autoplay') && !reducedMotion()) this.#playing = true;
      this.#syncButtons();
      this.dispatchEvent(new CustomEvent('load', { detail: r }));
      await this.#update();
    } catch (e) {
      if (client !== this.#client) return;
      if (client.failure) this.#fail(client.failure);
      else this.#fail(e instanceof Error ? e : new Error(String(e)), false);
    }
  }

  /** Starts (or resumes) the simulation; it advances while the element is on screen and the tab visible. */
  async play() { this.#playing = true; this.#syncButtons(); await this.#update(); }
  /** Stops the simulation. */
  async pause() { this.#playing = false; this.#syncButtons(); await this.#update(); }
  /** play() or pause(). */
  toggle() { return this.#playing ? this.pause() : this.play(); }
}

if (!customElements.get('chemoswim-demo')) customElements.define('chemoswim-demo', ChemoswimDemo);
