// <chemoswim-demo scene="S4" autoplay controls speed="max"></chemoswim-demo>
// A self-contained custom element: shadow DOM, its own canvas and its own simulation worker.
// One script tag:  <script type="module" src="https://…/chemoswim/www/embed.js"></script>
import { createClient } from './sdk/client.js';
import { createRenderer } from './render.js';

const CSS = `
:host { display: block; position: relative; font: 13px system-ui, sans-serif; color: #1d2733; aspect-ratio: 16 / 9; min-height: 160px; background: #fbfbf8; border: 1px solid #e2e2dc; border-radius: 8px; overflow: hidden; contain: content; }
canvas { position: absolute; inset: 0; width: 100%; height: 100%; display: block; touch-action: none; }
.bar { position: absolute; left: 0; right: 0; bottom: 0; display: flex; gap: .5rem; align-items: center; padding: .3rem .5rem; background: rgba(255,255,255,.85); border-top: 1px solid #e2e2dc; font-variant-numeric: tabular-nums; }
.bar[hidden] { display: none; }
button { font: inherit; padding: .15rem .6rem; border: 1px solid #c9ccd1; border-radius: 5px; background: #fff; cursor: pointer; }
.title { position: absolute; left: .5rem; top: .35rem; background: rgba(255,255,255,.8); padding: 0 .35rem; border-radius: 4px; }
.title b { color: #1468b4; }
.info { margin-left: auto; color: #66707c; }
.err { color: #d9412b; }
`;

const SPEEDS = { max: Infinity, realtime: 5 };

export class ChemoswimDemo extends HTMLElement {
  static observedAttributes = ['scene', 'controls', 'autoplay', 'speed'];
  #client = null;
  #renderer = null;
  #raf = 0;
  #latest = null;
  #running = false;
  #root;

  constructor() {
    super();
    this.#root = this.attachShadow({ mode: 'open' });
    this.#root.innerHTML = `<style>${CSS}</style><canvas part="canvas"></canvas><div class="title" part="title"></div>
      <div class="bar" part="controls"><button class="play">▶</button><button class="step">step</button><span class="info"></span></div>`;
  }

  get client() { return this.#client; }
  get running() { return this.#running; }

  connectedCallback() {
    const canvas = this.#root.querySelector('canvas');
    this.#renderer = createRenderer(canvas, { scaleBarBottom: 44 });
    this.#client = createClient();
    this.#client.addEventListener('frame', (e) => { this.#latest = e.detail; });
    this.#client.addEventListener('crash', () => this.#info('restarting after a crash…', true));
    this.#root.querySelector('.play').onclick = () => this.toggle();
    this.#root.querySelector('.step').onclick = async () => { await this.pause(); await this.#client.step(1); };
    this.#renderer.enableDrag((i, x, y, s) => this.#client.setSource(i, x, y, s).catch(() => {}));
    this.#syncControls();
    const loop = () => {
      if (this.#latest) {
        const f = this.#latest;
        this.#latest = null;
        this.#renderer.draw(f);
        const v = this.#renderer.fieldRequest(64);
        if (v) this.#client.setView(v).catch(() => {});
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
    this.#client?.close();
    this.#client = null;
  }

  attributeChangedCallback(name, old, value) {
    if (!this.#client || old === value) return;
    if (name === 'scene') this.load(value ?? 'S1');
    if (name === 'controls') this.#syncControls();
    if (name === 'speed' && this.#running) this.#client.setSpeed(this.#speed());
  }

  #speed() {
    const s = this.getAttribute('speed') ?? 'max';
    return SPEEDS[s] ?? (Number(s) > 0 ? Number(s) : Infinity);
  }

  #syncControls() { this.#root.querySelector('.bar').hidden = !this.hasAttribute('controls'); }

  #info(text, error = false) {
    const el = this.#root.querySelector('.info');
    el.textContent = text;
    el.classList.toggle('err', error);
  }

  async load(scene) {
    try {
      const r = await this.#client.load(scene);
      this.#renderer.reset(r);
      await this.#client.setView(this.#renderer.fieldRequest(64, true));
      this.#root.querySelector('.title').innerHTML = r.preset ? `<b>${r.preset.movie}</b> ` : '';
      this.#root.querySelector('.title').append(r.preset?.title ?? 'custom scene');
      this.dispatchEvent(new CustomEvent('load', { detail: r }));
      if (this.hasAttribute('autoplay')) await this.play();
    } catch (e) {
      this.#info(e.message, true);
      this.dispatchEvent(new CustomEvent('error', { detail: e }));
    }
  }

  async play() { this.#running = true; this.#root.querySelector('.play').textContent = '❚❚'; await this.#client.run({ stepsPerSecond: this.#speed() }); }
  async pause() { this.#running = false; this.#root.querySelector('.play').textContent = '▶'; await this.#client.pause(); }
  toggle() { return this.#running ? this.pause() : this.play(); }
}

if (!customElements.get('chemoswim-demo')) customElements.define('chemoswim-demo', ChemoswimDemo);
