/**
 * The `<chemoswim-demo>` custom element (`import 'chemoswim/embed'`): a scene with its own shadow
 * DOM, canvas and simulation worker, defined on import.
 *
 * ```html
 * <chemoswim-demo scene="S4" autoplay controls speed="realtime"></chemoswim-demo>
 * ```
 *
 * One module script loads it from any origin (served with CORS, as from a CDN): the worker starts
 * from a `blob:` URL, and the `.wasm` (inlined as base64) and the policies are JavaScript modules
 * imported like the script itself. A page's Content-Security-Policy needs only `script-src` with
 * the script's origin and `'wasm-unsafe-eval'`, and `worker-src blob:` (plus `connect-src` for the
 * `wasm` and `policies` URLs, if set).
 *
 * Attributes:
 * - `scene`: a preset name or movie id (default `S1`); changing it reloads;
 * - `autoplay`: play once loaded, unless the user prefers reduced motion (`prefers-reduced-motion:
 *   reduce`: a still frame and a play button instead);
 * - `controls`: the play/pause/step bar;
 * - `speed`: `realtime` (the default: one time unit per second, i.e. 1/dt control steps per second,
 *   5 at the default dt = 0.2), `max` (as fast as the worker can), or a number of control steps per
 *   second; changing it applies at once;
 * - `wasm`: URL of a `chemoswim_bg.wasm` to run instead of the inlined one (read when the element
 *   connects);
 * - `policies`: base URL of a folder of the pretrained policies' `<name>.json` instead of the
 *   package's modules (read when the element connects).
 *
 * A playing element advances only while it is on screen (IntersectionObserver) and its tab is
 * visible, and resumes by itself. When it cannot start or a scene fails to load it shows the
 * message inside the element and dispatches an `error` event.
 *
 * @module chemoswim/embed
 */
import type { Client, LoadResult } from './sdk/client.js';
import type { SceneName } from './sdk/index.js';

/**
 * The attributes the element observes (their changes apply at once); `wasm` and `policies` are
 * read when it connects.
 */
export type ChemoswimDemoAttribute = 'scene' | 'controls' | 'autoplay' | 'speed';

/**
 * The events of a {@link ChemoswimDemo}, by type: those of every element, with its own `load` and
 * `error` (custom events, not the page-load and script-error events of that name).
 */
export interface ChemoswimDemoEventMap extends Omit<HTMLElementEventMap, 'load' | 'error'> {
  /** A scene has loaded (its config, walls, first metrics and preset). */
  load: CustomEvent<LoadResult>;
  /**
   * Something failed: the worker or the WebAssembly module could not start (the element stays
   * stopped), a scene did not load, or the worker reported an error while running; the element also
   * shows the message. A crash of the worker is not an `error`: it restarts with the same scene
   * (up to 5 times, then an `error`).
   */
  error: CustomEvent<Error>;
}

/** The `<chemoswim-demo>` element. */
export class ChemoswimDemo extends HTMLElement {
  /** The attributes whose changes the element follows. */
  static observedAttributes: ChemoswimDemoAttribute[];
  /** The element's worker client while it is connected (`null` before and after). */
  readonly client: Client | null;
  /**
   * Whether the simulation is advancing right now: playing, loaded, on screen, the tab visible and
   * nothing failed.
   */
  readonly running: boolean;
  /**
   * Whether {@link ChemoswimDemo.play} is in effect (after `autoplay` or a click on play), also while
   * the element is suspended off-screen or in a hidden tab; {@link ChemoswimDemo.pause} clears it.
   */
  readonly playing: boolean;
  /**
   * Loads a scene (the `scene` attribute does so too); plays it with `autoplay`. Never rejects: a
   * failure shows its message and dispatches an `error` event.
   * @param scene A preset name or a movie id.
   */
  load(scene: SceneName): Promise<void>;
  /**
   * Plays the scene at the `speed` attribute's rate (control steps per second of wall time); it
   * advances while the element is on screen and the tab visible.
   */
  play(): Promise<void>;
  /** Pauses the scene; it stays paused when the element comes back on screen. */
  pause(): Promise<void>;
  /** Plays if paused, pauses if playing. */
  toggle(): Promise<void>;
  /**
   * Listens to one of the element's events, typed by {@link ChemoswimDemoEventMap}.
   * @param type The event type.
   * @param listener The listener.
   * @param options As `EventTarget.addEventListener`'s.
   */
  addEventListener<K extends keyof ChemoswimDemoEventMap>(type: K, listener: (this: ChemoswimDemo, ev: ChemoswimDemoEventMap[K]) => any, options?: boolean | AddEventListenerOptions): void;
  /**
   * Listens to any other event.
   * @param type The event type.
   * @param listener The listener.
   * @param options As `EventTarget.addEventListener`'s.
   */
  addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
  /**
   * Removes a listener of one of the element's events.
   * @param type The event type.
   * @param listener The listener.
   * @param options As `EventTarget.removeEventListener`'s.
   */
  removeEventListener<K extends keyof ChemoswimDemoEventMap>(type: K, listener: (this: ChemoswimDemo, ev: ChemoswimDemoEventMap[K]) => any, options?: boolean | EventListenerOptions): void;
  /**
   * Removes a listener of any other event.
   * @param type The event type.
   * @param listener The listener.
   * @param options As `EventTarget.removeEventListener`'s.
   */
  removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void;
}

declare global {
  interface HTMLElementTagNameMap {
    /** The chemoswim scene element. */
    'chemoswim-demo': ChemoswimDemo;
  }
}
