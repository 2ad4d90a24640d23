// Loads each MJCF file given in MuJoCo's official WebAssembly build (@mujoco/mujoco: the current
// MuJoCo, not the simulator's 2.2.2), steps it STEPS times and prints what
// tests/export/contact_report.cpp prints for 2.2.2: which pairs of geoms touch after step REPORT_AT
// and how many contacts each makes. Exits 1
// naming the model when MuJoCo refuses it or warns, a state is not a number, or a model with listed
// pairs has a geom that could collide beyond them or a contact that is not one of them.
// usage: node contact_report.mjs STEPS REPORT_AT MODEL.xml...   (the files beside a model — its parts and
// height field — are read from its folder)
import fs from 'node:fs';
import path from 'node:path';
import loadMujoco from '@mujoco/mujoco';

const [stepsArgument, reportAtArgument, ...models] = process.argv.slice(2);
const steps = Number(stepsArgument), reportAt = Number(reportAtArgument);
if (!Number.isInteger(steps) || !Number.isInteger(reportAt) || reportAt < 1 || reportAt > steps || models.length === 0) {
  console.error('usage: node contact_report.mjs STEPS REPORT_AT MODEL.xml...');
  process.exit(2);
}
const mujoco = await loadMujoco();
console.error(`MuJoCo ${mujoco.mj_versionString()} (@mujoco/mujoco)`);
const geomType = mujoco.mjtObj.mjOBJ_GEOM.value;

function fail(file, problem) {
  console.error(`error: ${file}: ${problem}`);
  process.exit(1);
}

function geomName(model, geom) {
  return mujoco.mj_id2name(model, geomType, geom) || `geom${geom}`;
}

function pairKey(a, b) {
  return a < b ? `${a} ${b}` : `${b} ${a}`;
}

// Each contact as [geom1, geom2]. data.contact is a copy, to be deleted.
function contactGeoms(data) {
  const copy = data.contact;
  const geoms = [];
  for (let i = 0; i < data.ncon; ++i) {
    const c = copy.get(i);
    geoms.push([c.geom1, c.geom2]);
    c.delete();
  }
  copy.delete();
  return geoms;
}

function check(file, model, data, listed, step) {
  for (const array of [data.qpos, data.qvel])
    if (array.some((x) => !Number.isFinite(x))) fail(file, `a state that is not a number after step ${step}`);
  const warnings = data.warning;  // a view into mjData: nothing to delete
  for (let w = 0; w < warnings.size(); ++w) {
    const stat = warnings.get(w);
    if (stat.number > 0) fail(file, `MuJoCo warned after step ${step}: ${mujoco.mju_warningText(w, stat.lastinfo)}`);
  }
  if (model.npair === 0) return;
  for (const [g1, g2] of contactGeoms(data))
    if (!listed.has(pairKey(g1, g2)))
      fail(file, `a contact that is not a listed pair after step ${step}: ${geomName(model, g1)} / ${geomName(model, g2)}`);
}

function contacts(model, data) {
  const count = new Map();
  for (const [g1, g2] of contactGeoms(data)) {
    const key = [geomName(model, g1), geomName(model, g2)].sort().join('/');
    count.set(key, (count.get(key) ?? 0) + 1);
  }
  return [...count.keys()].sort().map((key) => ` ${key}:${count.get(key)}`).join('');
}

for (const [index, file] of models.entries()) {
  const folder = `/models/${index}`;
  mujoco.FS.mkdirTree(folder);
  for (const name of fs.readdirSync(path.dirname(file)))
    mujoco.FS.writeFile(`${folder}/${name}`, fs.readFileSync(path.join(path.dirname(file), name)));
  let model;
  try {
    model = mujoco.MjModel.from_xml_path(`${folder}/${path.basename(file)}`);
  } catch (e) {
    fail(file, `MuJoCo ${mujoco.mj_versionString()} refuses it: ${String(e.message ?? e).trim()}`);
  }
  const listed = new Set();
  for (let p = 0; p < model.npair; ++p) listed.add(pairKey(model.pair_geom1[p], model.pair_geom2[p]));
  // With listed pairs, nothing else may collide: no geom takes part in MuJoCo's own sweep.
  if (model.npair > 0)
    for (let g = 0; g < model.ngeom; ++g)
      if (model.geom_contype[g] !== 0 || model.geom_conaffinity[g] !== 0)
        fail(file, `geom ${geomName(model, g)} collides beyond the listed pairs (contype ${model.geom_contype[g]}, ` +
                   `conaffinity ${model.geom_conaffinity[g]})`);
  const data = new mujoco.MjData(model);
  for (let step = 1; step <= steps; ++step) {
    mujoco.mj_step(model, data);
    check(file, model, data, listed, step);
    if (step === reportAt)
      console.log(`${path.basename(file)}: ${model.nbody} bodies, ${model.ngeom} geoms, ${model.npair} listed pairs; ` +
                  `after step ${step}:${contacts(model, data)}`);
  }
  data.delete();
  model.delete();
}
