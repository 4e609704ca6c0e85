// Reads the layers test_usd_export writes (UsdReaderSamples) with TinyUSDZ, an independent USD
// parser, and checks what it found: the prims, their types, composed transforms (the presets'
// axes), mesh points and the time samples of the animation.
// usage: node usd_tinyusdz_check.mjs TINYUSDZ_PACKAGE_DIR LAYER_DIR
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [packageDir, layerDir] = process.argv.slice(2);
// The npm build targets browsers only; a renderer-like environment lets it run under node, and
// the wasm is handed over directly instead of fetched.
globalThis.window = globalThis;
process.type = 'renderer';
const init = (await import(pathToFileURL(path.join(packageDir, 'tinyusdz.js')))).default;
const native = await init({ wasmBinary: fs.readFileSync(path.join(packageDir, 'tinyusdz.wasm')) });

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}

function load(name) {
  const data = new Uint8Array(fs.readFileSync(path.join(layerDir, name)));
  const stage = new native.TinyUSDZLoaderNative();
  const loaded = stage.loadFromBinary(data, name);
  check(loaded, `${name}: loads as a stage ${loaded ? '' : stage.error()}`);
  const layer = new native.TinyUSDZLoaderNative();
  const parsed = layer.loadAsLayerFromBinary(data, name);
  check(parsed, `${name}: parses as a layer ${parsed ? '' : layer.error()}`);
  const nodes = new Map();
  const walk = (n) => {
    nodes.set(n.absPath, n);
    for (const c of n.children || []) walk(c);
  };
  if (loaded) walk(stage.getDefaultRootNode());
  return { stage, nodes, text: parsed ? layer.layerToString() : '' };
}

function near(a, b, tolerance = 1e-6) {
  return a.length === b.length && a.every((x, i) => Math.abs(x - b[i]) <= tolerance);
}

function translation(node) {
  return node ? Array.from(node.globalMatrix).slice(12, 15) : [];
}

function expectPrim(l, file, primPath, type) {
  const node = l.nodes.get(primPath);
  check(node && node.nodeType === type, `${file}: ${primPath} is a ${type} (${node?.nodeType})`);
  return node;
}

{
  const file = 'scene.usda';
  const l = load(file);
  expectPrim(l, file, '/Scene/Tetra', 'mesh');
  expectPrim(l, file, '/Scene/Cameras/front', 'camera');
  check(near(translation(l.nodes.get('/Scene/Hair')), [0, 1, 0]), `${file}: Hair is 1 m up`);
  check(near(translation(l.nodes.get('/Scene/Cameras/front')), [0, 0, 2]),
        `${file}: the camera is at (0, 0, 2)`);
  const mesh = l.stage.numMeshes() > 0 ? l.stage.getMesh(0) : null;
  check(mesh && near(Array.from(mesh.points), [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1]),
        `${file}: the tetrahedron's points`);
  check(mesh && mesh.faceVertexIndices.length === 12, `${file}: the tetrahedron's faces`);
  const hair = /def BasisCurves "Hair"[\s\S]*?point3f\[\] points = \[([^\]]*)\]/.exec(l.text);
  const points = hair ? hair[1].replace(/[()\s]/g, '').split(',').map(Number) : [];
  check(near(points, [0, 0, 0, 0, -0.1, 0, 0, -0.2, 0.01, 0.1, 0, 0, 0.1, -0.1, 0]),
        `${file}: the hair's points`);
  check(/int\[\] curveVertexCounts = \[3, 2\]/.test(l.text), `${file}: curve vertex counts`);
  check(/int\[\] primvars:groom_guide = \[1, 1\]/.test(l.text), `${file}: the guides' groom_guide`);
  check(/GeomSubset "scalp"/.test(l.text), `${file}: the scalp subset`);
}
{
  const file = 'scene_blender.usda';
  const l = load(file);
  check(/upAxis = "Z"/.test(l.text), `${file}: z up`);
  check(near(translation(l.nodes.get('/Scene/Hair')), [0, 0, 1]), `${file}: Hair is 1 m up in z`);
  check(near(translation(l.nodes.get('/Scene/Cameras/front')), [0, -2, 0]),
        `${file}: the camera is at (0, -2, 0)`);
}
{
  const file = 'animated.usda';
  const l = load(file);
  expectPrim(l, file, '/Scene/Head_motion/Tetra', 'mesh');
  check(/endTimeCode = 2/.test(l.text), `${file}: end time code`);
  const samples = (name) => {
    const m = new RegExp(`${name}\\.timeSamples = \\{([\\s\\S]*?)\\n\\s*\\}`).exec(l.text);
    return m ? (m[1].match(/^\s*\d+(\.\d+)?:/gm) || []).length : 0;
  };
  check(samples('points') === 3, `${file}: three frames of strand points (${samples('points')})`);
  check(samples('xformOp:transform') === 3,
        `${file}: three head poses (${samples('xformOp:transform')})`);
}

console.log(failures ? `${failures} checks failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
