// <chemoswim-demo scene="S4" autoplay controls speed="max">
import type { Client, LoadResult } from './sdk/client.js';
export class ChemoswimDemo extends HTMLElement {
  static observedAttributes: string[];
  readonly client: Client | null;
  readonly running: boolean;
  load(scene: string): Promise<void>;
  play(): Promise<void>;
  pause(): Promise<void>;
  toggle(): Promise<void>;
}
declare global {
  interface HTMLElementTagNameMap { 'chemoswim-demo': ChemoswimDemo }
  interface HTMLElementEventMap { load: CustomEvent<LoadResult> | Event }
}
