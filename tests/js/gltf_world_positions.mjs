// gltf_world_positions.mjs: the reference glTF reader used by motionkb's C++ cross-check test.
//
// It loads .glb or .gltf files (buffers in the file, as data: URIs or as files beside a .gltf)
// with three.js's GLTFLoader, plays each animation with an AnimationMixer and prints the world
// position of every skin joint and animated node at the requested times, so that motionkb's own
// reading and forward kinematics can be compared against an independent implementation. It
// also prints each animation's userData (where GLTFLoader puts the animation's extras).
//
// Usage:  node gltf_world_positions.mjs --times T1,T2,... FILE...
// Output: one JSON object on stdout:
//   {"files": [{"file": path, "animations": [{"name": s, "duration": s, "userData": {...},
//      "samples": [{"time": t, "nodes": [{"node": i, "name": s, "position": [x, y, z]}, ...]}]}]}]}
// "node" is the node's index in the glTF file. Times past an animation's end are clamped by
// three.js as it plays a clip once. On any error: a message on stderr and exit status 1.

import { readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { AnimationMixer, LoadingManager, LoopOnce, Vector3 } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

function fail(message) {
	process.stderr.write(`gltf_world_positions: ${message}\n`);
	process.exit(1);
}
// A reference reader must stop on the loader's complaints instead of carrying on.
console.error = console.warn = (...args) => fail(args.map(String).join(' '));
// three's FileLoader (which reads a .gltf's data: URIs through fetch) reports progress with
// the browser's ProgressEvent, which Node does not have.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
	constructor(type, init = {}) {
		super(type);
		Object.assign(this, init);
	}
};

const args = process.argv.slice(2);
let times = null;
const files = [];
for (let i = 0; i < args.length; i++) {
	if (args[i] === '--times') {
		times = String(args[++i]).split(',').map(Number);
		if (times.some((t) => !Number.isFinite(t) || t < 0)) fail('--times needs non-negative numbers');
	} else if (!args[i].startsWith('--')) {
		files.push(args[i]);
	} else {
		fail(`unexpected argument '${args[i]}'`);
	}
}
if (times === null || files.length === 0) fail('usage: node gltf_world_positions.mjs --times T1,T2,... FILE...');

// External buffers: three's FileLoader fetches URLs, and Node's fetch reads no files, so the
// loader's resolved URL (the .gltf's folder + the buffer's URI) is handed over as a data: URL
// of that file's bytes.
function fileUrlAsData(url) {
	if (url.startsWith('data:')) return url;
	const bytes = readFileSync(decodeURIComponent(url));
	return `data:application/octet-stream;base64,${bytes.toString('base64')}`;
}

function load(file) {
	const bytes = readFileSync(file);
	const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
	const manager = new LoadingManager();
	manager.setURLModifier(fileUrlAsData);
	const folder = join(dirname(file), '/');
	return new Promise((resolve, reject) => new GLTFLoader(manager).parse(data, folder, resolve, reject));
}

const out = [];
for (const file of files) {
	let gltf;
	try {
		gltf = await load(file);
	} catch (e) {
		fail(`cannot load ${file}: ${e.message ?? e}`);
	}
	const json = gltf.parser.json;
	const wanted = new Set();
	for (const skin of json.skins ?? []) for (const j of skin.joints) wanted.add(j);
	for (const animation of json.animations ?? []) for (const c of animation.channels) wanted.add(c.target.node);
	const nodes = [];
	for (const index of [...wanted].sort((a, b) => a - b)) {
		nodes.push({ index, object: await gltf.parser.getDependency('node', index) });
	}
	const mixer = new AnimationMixer(gltf.scene);
	const animations = [];
	for (const clip of gltf.animations) {
		mixer.stopAllAction();
		const action = mixer.clipAction(clip);
		action.setLoop(LoopOnce, 1);
		action.clampWhenFinished = true;
		action.play();
		const samples = [];
		const p = new Vector3();
		for (const time of times) {
			action.time = Math.min(time, clip.duration);
			mixer.update(0);
			gltf.scene.updateMatrixWorld(true);
			samples.push({
				time,
				nodes: nodes.map(({ index, object }) => ({
					node: index,
					name: object.name,
					position: p.setFromMatrixPosition(object.matrixWorld).toArray(),
				})),
			});
		}
		animations.push({ name: clip.name, duration: clip.duration, userData: clip.userData, samples });
	}
	out.push({ file, animations });
}
process.stdout.write(JSON.stringify({ files: out }) + '\n');
