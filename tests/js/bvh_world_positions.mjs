// bvh_world_positions.mjs: the reference BVH reader used by motionkb's C++ cross-check test.
//
// It reads a BVH file with three.js's BVHLoader, an implementation independent of motionkb's, plays
// the clip with an AnimationMixer and prints every joint's world position at each selected frame,
// so that the C++ reader's forward kinematics can be compared against it.
//
// Usage:  node bvh_world_positions.mjs FILE.bvh [--every N]      (N defaults to 1: every frame)
// Output: one JSON object on stdout:
//   {"joints": [name, ...], "frame_time": s, "frame_count": n,
//    "frames": [{"frame": f, "positions": [[x, y, z], ...]}, ...]}
// "joints" lists the real joints in file order (End Sites left out) and each "positions" list is in
// that order, in the file's own units. On any error: a message on stderr and exit status 1.
//
// Note: three stores key times and values as Float32, so results agree with a float64
// evaluation to about 1e-7 relative, not to the last bit.

import { readFileSync } from 'node:fs';
import { AnimationMixer, Vector3 } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';

function fail(message) {
	process.stderr.write(`bvh_world_positions: ${message}\n`);
	process.exit(1);
}

// BVHLoader and the animation system report malformed input or unbound tracks on the console and
// carry on with garbage; a reference reader must stop instead.
console.error = console.warn = (...args) => fail(args.map(String).join(' '));

const args = process.argv.slice(2);
let file = null;
let every = 1;
for (let i = 0; i < args.length; i++) {
	if (args[i] === '--every') {
		every = Number(args[++i]);
		if (!Number.isInteger(every) || every < 1) fail('--every needs a positive integer');
	} else if (file === null && !args[i].startsWith('--')) {
		file = args[i];
	} else {
		fail(`unexpected argument '${args[i]}'\nusage: node bvh_world_positions.mjs FILE.bvh [--every N]`);
	}
}
if (file === null) fail('usage: node bvh_world_positions.mjs FILE.bvh [--every N]');

let text;
try {
	text = readFileSync(file, 'utf8');
} catch (e) {
	fail(`cannot read ${file}: ${e.message}`);
}

let skeleton, clip;
try {
	({ skeleton, clip } = new BVHLoader().parse(text));
} catch (e) {
	fail(`cannot parse ${file}: ${e.message}`); // e.g. a truncated file or a short frame line
}

// BVHLoader names every End Site bone 'ENDSITE' and gives it no track.
const joints = skeleton.bones.filter((b) => !(b.name === 'ENDSITE' && b.children.length === 0));
const names = joints.map((b) => b.name);
// Tracks are bound by name, so two joints sharing a name would silently get mixed-up motion.
const duplicate = names.find((n, i) => names.indexOf(n) !== i);
if (duplicate !== undefined) fail(`joint name '${duplicate}' occurs more than once`);

// The loader does not expose the frame time; read it as it does (third token of that line).
const frameTimeLine = text.split(/[\r\n]+/).find((l) => /^\s*Frame\s+Time:/i.test(l));
const frameTime = frameTimeLine === undefined ? NaN : parseFloat(frameTimeLine.trim().split(/\s+/)[2]);
if (!(frameTime > 0)) fail('missing or invalid "Frame Time:"');
const keyTimes = clip.tracks[0].times; // one key per frame, at f * frameTime (stored as Float32)
const frameCount = keyTimes.length;

const root = skeleton.bones[0];
const mixer = new AnimationMixer(root);
const action = mixer.clipAction(clip).play();

const frames = [];
const p = new Vector3();
for (let f = 0; f < frameCount; f += every) {
	// Evaluate exactly at key f. Its stored time is Float32(f * frameTime); the float64 value
	// f * frameTime may fall just before or after it and blend in a trace of a neighbouring frame.
	// update(0) sets no loop state, so the last frame is not wrapped around to frame 0.
	action.time = keyTimes[f];
	mixer.update(0);
	root.updateMatrixWorld(true);
	frames.push({ frame: f, positions: joints.map((b) => p.setFromMatrixPosition(b.matrixWorld).toArray()) });
}

process.stdout.write(JSON.stringify({ joints: names, frame_time: frameTime, frame_count: frameCount, frames }) + '\n');
