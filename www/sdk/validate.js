// Argument checks of the chemoswim SDK, run before anything reaches the WebAssembly instance.
// wasm-bindgen's glue converts silently (a number where a string is expected corrupts the instance's
// memory and traps it for good; 2**32 + 5 becomes 5, NaN and 'abc' become 0, 1.5 becomes 1), so every
// public entry point checks its arguments here and throws a TypeError (wrong type) or a RangeError
// (wrong value) that names the argument, leaving the instance untouched.

/** Most control steps of one `Simulation.step(n)` (or `benchSteps`) call; the worker chunks longer runs. */
export const MAX_STEPS_PER_CALL = 10000;
/** Most points along one side of a sampled grid (`nx`, `ny`). */
export const MAX_GRID_SIDE = 1024;
/** Longest JSON text handed to the instance (checkpoints of large runs stay well below). */
export const MAX_TEXT = 256 * 1024 * 1024;
/** Deepest nesting of a config object. */
export const MAX_DEPTH = 64;

const show = (v) => {
  if (typeof v === 'string') return JSON.stringify(v.length > 40 ? v.slice(0, 40) + '…' : v);
  if (typeof v === 'bigint') return `${v}n`;
  if (typeof v === 'function') return 'a function';
  if (typeof v === 'symbol') return String(v);
  if (Array.isArray(v)) return 'an array';
  if (v === null) return 'null';
  if (typeof v === 'object') return Object.prototype.toString.call(v).slice(8, -1) === 'Object' ? 'an object' : `a ${v.constructor?.name ?? 'object'}`;
  return String(v);
};

/** `value` must be a string (at most MAX_TEXT long). */
export function string(name, value) {
  if (typeof value !== 'string') throw new TypeError(`chemoswim: ${name} must be a string (got ${show(value)})`);
  if (value.length > MAX_TEXT) throw new RangeError(`chemoswim: ${name} is ${value.length} characters long (at most ${MAX_TEXT})`);
  return value;
}

/** `value` must be a finite number. */
export function number(name, value) {
  if (typeof value !== 'number') throw new TypeError(`chemoswim: ${name} must be a number (got ${show(value)})`);
  if (!Number.isFinite(value)) throw new RangeError(`chemoswim: ${name} must be a finite number (got ${value})`);
  return value;
}

/** `value` must be an integer in [min, max]. */
export function integer(name, value, min, max) {
  if (typeof value !== 'number') throw new TypeError(`chemoswim: ${name} must be an integer (got ${show(value)})`);
  if (!Number.isInteger(value) || value < min || value > max) {
    throw new RangeError(`chemoswim: ${name} must be an integer in [${min}, ${max}] (got ${value})`);
  }
  return value;
}

/**
 * `value` must be plain data: null, booleans, strings, finite numbers, arrays and plain objects of
 * them (no NaN or Infinity, which JSON would turn into null; no cycles; at most MAX_DEPTH deep);
 * `undefined` stands for an absent field.
 */
export function data(name, value, depth = 0, seen = new Set()) {
  if (depth > MAX_DEPTH) throw new RangeError(`chemoswim: ${name} is nested more than ${MAX_DEPTH} levels deep`);
  switch (typeof value) {
    case 'string': case 'boolean': case 'undefined': return value; // undefined: an absent field
    case 'number':
      if (!Number.isFinite(value)) throw new RangeError(`chemoswim: ${name} must be a finite number (got ${value})`);
      return value;
    case 'object': break;
    default: throw new TypeError(`chemoswim: ${name} must be JSON data (got ${show(value)})`);
  }
  if (value === null) return value;
  if (seen.has(value)) throw new TypeError(`chemoswim: ${name} is cyclic`);
  seen.add(value);
  if (Array.isArray(value)) value.forEach((v, i) => data(`${name}[${i}]`, v, depth + 1, seen));
  else if (ArrayBuffer.isView(value) && !(value instanceof DataView)) {
    Array.prototype.forEach.call(value, (v, i) => data(`${name}[${i}]`, typeof v === 'bigint' ? Number(v) : v, depth + 1, seen));
  } else {
    const proto = Object.getPrototypeOf(value);
    if (proto !== Object.prototype && proto !== null) throw new TypeError(`chemoswim: ${name} must be a plain object (got ${show(value)})`);
    for (const [k, v] of Object.entries(value)) data(`${name}.${k}`, v, depth + 1, seen);
  }
  seen.delete(value);
  return value;
}

/** `value` must be a plain object (checked as `data`), or undefined/null when `optional`. */
export function object(name, value, { optional = false } = {}) {
  if (value === undefined || value === null) {
    if (optional) return null;
    throw new TypeError(`chemoswim: ${name} must be an object (got ${show(value)})`);
  }
  if (typeof value !== 'object' || Array.isArray(value) || ArrayBuffer.isView(value)) {
    throw new TypeError(`chemoswim: ${name} must be an object (got ${show(value)})`);
  }
  return data(name, value);
}

/** `value` must be an options object (absent: `{}`); its fields are checked by the caller. */
export function options(name, value) {
  if (value === undefined || value === null) return {};
  if (typeof value !== 'object' || Array.isArray(value) || ArrayBuffer.isView(value)) {
    throw new TypeError(`chemoswim: ${name} must be an object (got ${show(value)})`);
  }
  return value;
}

/** A JSON text, or a plain object that is turned into one. */
export function jsonText(name, value) {
  if (typeof value === 'string') return string(name, value);
  if (value !== null && typeof value === 'object' && !Array.isArray(value)) return JSON.stringify(object(name, value));
  throw new TypeError(`chemoswim: ${name} must be a JSON string or an object (got ${show(value)})`);
}

/** An array or typed array of finite numbers, as a Float64Array. */
export function numbers(name, value) {
  if (!(Array.isArray(value) || (ArrayBuffer.isView(value) && !(value instanceof DataView)))) {
    throw new TypeError(`chemoswim: ${name} must be an array of numbers (got ${show(value)})`);
  }
  const out = new Float64Array(value.length);
  for (let i = 0; i < value.length; i++) {
    const v = value[i];
    if (typeof v !== 'number') throw new TypeError(`chemoswim: ${name}[${i}] must be a number (got ${show(v)})`);
    if (!Number.isFinite(v)) throw new RangeError(`chemoswim: ${name}[${i}] must be a finite number (got ${v})`);
    out[i] = v;
  }
  return out;
}

/** A control-step count: an integer in [1, MAX_STEPS_PER_CALL]. */
export const steps = (name, n) => integer(name, n, 1, MAX_STEPS_PER_CALL);

/** The six arguments of a sampled grid. */
export function grid(x0, y0, x1, y1, nx, ny) {
  number('x0', x0); number('y0', y0); number('x1', x1); number('y1', y1);
  for (const v of [nx, ny]) {
    if (typeof v !== 'number') throw new TypeError(`chemoswim: sample grid: nx and ny must be integers (got ${show(nx)} x ${show(ny)})`);
    if (!Number.isInteger(v) || v < 1 || v > MAX_GRID_SIDE) {
      throw new RangeError(`chemoswim: sample grid: nx and ny must be integers in [1, ${MAX_GRID_SIDE}] (got ${nx} x ${ny})`);
    }
  }
}
