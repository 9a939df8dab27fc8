// The error class of a dead WebAssembly instance, shared by the SDK (index.js) and the worker client
// (client.js), so that `e instanceof ChemoswimCrash` holds for the errors of both.

/** An Error thrown after the WebAssembly instance trapped (a panic): the instance must be replaced. */
export class ChemoswimCrash extends Error {
  constructor(message) {
    super(message);
    this.name = 'ChemoswimCrash';
  }
}
