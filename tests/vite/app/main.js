// A tiny app that uses the package the way a bundler user would.
import { init, presets, Simulation } from 'chemoswim';
import { createClient } from 'chemoswim/worker';
import 'chemoswim/embed';

await init();
// the .wasm has no weights compiled in: Simulation.load fetches the policies the scene needs
const sim = await Simulation.load(presets()[0].name);
sim.step(5);
document.title = `steps ${sim.metrics().steps}`;
const client = createClient();
client.load('S1').then(() => client.step(3)).then((m) => { document.body.dataset.workerSteps = String(m.steps); });
