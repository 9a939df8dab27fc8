/**
 * The `<chemoswim-demo>` custom element (`import 'chemoswim/embed'`): a scene with its own shadow
 * DOM, canvas and simulation worker, defined on import.
 *
 * ```html
 * <chemoswim-demo scene="S4" autoplay controls speed="realtime"></chemoswim-demo>
 * ```
 *
 * Attributes: `scene` (a preset name or movie id; changing it reloads; default `S1`), `autoplay`,
 * `controls` (the play/pause/step bar), `speed` (`max`, `realtime` = 5 control steps per second,
 * one time unit per second at the default dt, or a number of control steps per second; default `max`).
 *
 * @module chemoswim/embed
 */
import type { Client, LoadResult } from './sdk/client.js';
import type { SceneName } from './sdk/index.js';

/** The attributes the element observes. */
export type ChemoswimDemoAttribute = 'scene' | 'controls' | 'autoplay' | 'speed';

/**
 * The events of a {@link ChemoswimDemo}, by type: those of every element, with its own `load` and
 * `error` (custom events, not the page-load and script-error events of that name).
 */
export interface ChemoswimDemoEventMap extends Omit<HTMLElementEventMap, 'load' | 'error'> {
  /** A scene has loaded (its config, walls, first metrics and preset). */
  load: CustomEvent<LoadResult>;
  /** Loading a scene failed (the element also shows the message). */
  error: CustomEvent<Error>;
}

/** The `<chemoswim-demo>` element. */
export class ChemoswimDemo extends HTMLElement {
  /** The attributes whose changes the element follows. */
  static observedAttributes: ChemoswimDemoAttribute[];
  /** The element's worker client while it is connected (`null` before and after). */
  readonly client: Client | null;
  /** Whether the scene is playing. */
  readonly running: boolean;
  /**
   * Loads a scene (the `scene` attribute does so too); plays it with `autoplay`. Never rejects: a
   * failure shows its message and dispatches an `error` event.
   * @param scene A preset name or a movie id.
   */
  load(scene: SceneName): Promise<void>;
  /** Plays the scene at the `speed` attribute's rate. */
  play(): Promise<void>;
  /** Pauses the scene. */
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
