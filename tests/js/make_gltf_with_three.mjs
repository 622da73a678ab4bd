// make_gltf_with_three.mjs: writes glTF files with three.js's GLTFExporter, a writer that is
// not motionkb's, from a known animation, and the world positions three.js itself computes for
// that animation, so that motionkb's glTF import can be checked against another tool's file.
//
// Usage:  node make_gltf_with_three.mjs OUTDIR
// Writes: OUTDIR/three_skinned.glb    a skinned box character under a moved, turned "Armature"
//                                     group: LINEAR rotations, a root translation, a STEP
//                                     rotation track and a scale track on a leaf bone
//         OUTDIR/three_hierarchy.glb  the same bones with no mesh or skin (the animated node
//                                     hierarchy is the skeleton), two animations
//         OUTDIR/expected.json        {"fps": f, "files": {"three_skinned.glb": {CLIP:
//                                     {"frames": n, "positions": {BONE: [[x, y, z] per frame]}}}}}
// Prints {"written": [file names]} on stdout.
// Positions are in the scene's world (metres), at frame f's time f / fps. On any error: a
// message on stderr and exit status 1.

import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import {
	AnimationClip,
	AnimationMixer,
	Bone,
	BoxGeometry,
	Float32BufferAttribute,
	Group,
	InterpolateDiscrete,
	LoopOnce,
	MeshStandardMaterial,
	QuaternionKeyframeTrack,
	Scene,
	Skeleton,
	SkinnedMesh,
	Uint16BufferAttribute,
	Vector3,
	VectorKeyframeTrack,
	Quaternion,
	Euler,
} from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';

function fail(message) {
	process.stderr.write(`make_gltf_with_three: ${message}\n`);
	process.exit(1);
}
console.error = console.warn = (...args) => fail(args.map(String).join(' '));

// GLTFExporter turns its output into a GLB with the browser's FileReader; Node has Blob only.
globalThis.FileReader ??= class FileReader {
	readAsArrayBuffer(blob) {
		blob.arrayBuffer().then((buffer) => {
			this.result = buffer;
			this.onload?.({ target: this });
			this.onloadend?.({ target: this });
		}, (e) => this.onerror?.(e));
	}
	readAsDataURL(blob) {
		blob.arrayBuffer().then((buffer) => {
			this.result = `data:${blob.type || 'application/octet-stream'};base64,${Buffer.from(buffer).toString('base64')}`;
			this.onload?.({ target: this });
			this.onloadend?.({ target: this });
		}, (e) => this.onerror?.(e));
	}
};

const outDir = process.argv[2];
if (!outDir) fail('usage: node make_gltf_with_three.mjs OUTDIR');
mkdirSync(outDir, { recursive: true });

const FPS = 24;
const FRAMES = 25; // one second

// Hips -> Spine -> Head, Hips -> LeftLeg -> LeftFoot, Hips -> RightLeg.
function makeBones() {
	const spec = [
		['Hips', null, [0, 0.9, 0]],
		['Spine', 'Hips', [0, 0.25, 0.02]],
		['Head', 'Spine', [0, 0.3, 0]],
		['LeftLeg', 'Hips', [0.1, -0.05, 0]],
		['LeftFoot', 'LeftLeg', [0, -0.8, 0.05]],
		['RightLeg', 'Hips', [-0.1, -0.05, 0]],
	];
	const bones = {};
	for (const [name, parent, offset] of spec) {
		const bone = new Bone();
		bone.name = name;
		bone.position.fromArray(offset);
		if (parent) bones[parent].add(bone);
		bones[name] = bone;
	}
	return bones;
}

function times() {
	return Array.from({ length: FRAMES }, (_, f) => f / FPS);
}

function rotationTrack(name, amplitude, phase, discrete = false) {
	const values = [];
	const q = new Quaternion();
	for (const t of times()) {
		q.setFromEuler(new Euler(amplitude * Math.sin(6 * t + phase), 0.5 * amplitude * Math.cos(4 * t + phase), 0.3 * amplitude * Math.sin(3 * t)));
		values.push(q.x, q.y, q.z, q.w);
	}
	return new QuaternionKeyframeTrack(`${name}.quaternion`, times(), values, discrete ? InterpolateDiscrete : undefined);
}

function walkClip(name, speed) {
	const root = [];
	for (const t of times()) root.push(0.02 * Math.sin(5 * t), 0.9 + 0.03 * Math.sin(10 * t), speed * t);
	const scale = [];
	for (const t of times()) scale.push(1 + 0.2 * t, 1, 1);
	return new AnimationClip(name, -1, [
		new VectorKeyframeTrack('Hips.position', times(), root),
		rotationTrack('Hips', 0.2, 0),
		rotationTrack('Spine', 0.3, 1),
		rotationTrack('Head', 0.4, 2, true),
		rotationTrack('LeftLeg', 0.6, 0.5),
		rotationTrack('LeftFoot', 0.5, 1.5),
		rotationTrack('RightLeg', 0.6, 3.6),
		new VectorKeyframeTrack('LeftFoot.scale', times(), scale),
	]);
}

function expectedPositions(scene, bones, clip) {
	const mixer = new AnimationMixer(scene);
	const action = mixer.clipAction(clip);
	action.setLoop(LoopOnce, 1);
	action.clampWhenFinished = true;
	action.play();
	const positions = {};
	for (const name of Object.keys(bones)) positions[name] = [];
	const p = new Vector3();
	for (const t of times()) {
		action.time = t;
		mixer.update(0);
		scene.updateMatrixWorld(true);
		for (const [name, bone] of Object.entries(bones)) positions[name].push(p.setFromMatrixPosition(bone.matrixWorld).toArray());
	}
	action.stop();
	return { frames: FRAMES, positions };
}

async function exportGlb(scene, clips, file) {
	const glb = await new GLTFExporter().parseAsync(scene, { binary: true, animations: clips });
	writeFileSync(join(outDir, file), Buffer.from(glb));
}

const expected = { fps: FPS, files: {} };

// A skinned character: a box mesh bound to the six bones, under a moved and turned group.
{
	const scene = new Scene();
	const armature = new Group();
	armature.name = 'Armature';
	armature.position.set(1, 0, -2);
	armature.rotation.set(0, Math.PI / 2, 0);
	scene.add(armature);
	const bones = makeBones();
	armature.add(bones.Hips);
	const geometry = new BoxGeometry(0.3, 1.8, 0.2, 1, 6, 1);
	geometry.translate(0, 0.9, 0);
	const count = geometry.attributes.position.count;
	const indices = [];
	const weights = [];
	for (let v = 0; v < count; v++) {
		const y = geometry.attributes.position.getY(v);
		indices.push(y > 1.1 ? 1 : y > 0.6 ? 0 : 3, 0, 0, 0);
		weights.push(1, 0, 0, 0);
	}
	geometry.setAttribute('skinIndex', new Uint16BufferAttribute(indices, 4));
	geometry.setAttribute('skinWeight', new Float32BufferAttribute(weights, 4));
	const mesh = new SkinnedMesh(geometry, new MeshStandardMaterial());
	mesh.name = 'Body';
	const ordered = ['Hips', 'Spine', 'Head', 'LeftLeg', 'LeftFoot', 'RightLeg'].map((n) => bones[n]);
	armature.add(mesh);
	scene.updateMatrixWorld(true);
	mesh.bind(new Skeleton(ordered));
	const clip = walkClip('three_walk', 1.1);
	expected.files['three_skinned.glb'] = { three_walk: expectedPositions(scene, bones, clip) };
	await exportGlb(scene, [clip], 'three_skinned.glb');
}

// The same bones with no mesh and no skin, and two animations.
{
	const scene = new Scene();
	const bones = makeBones();
	scene.add(bones.Hips);
	const clips = [walkClip('three_walk_slow', 0.6), walkClip('three_walk_fast', 1.8)];
	expected.files['three_hierarchy.glb'] = {};
	for (const clip of clips) expected.files['three_hierarchy.glb'][clip.name] = expectedPositions(scene, bones, clip);
	await exportGlb(scene, clips, 'three_hierarchy.glb');
}

writeFileSync(join(outDir, 'expected.json'), JSON.stringify(expected) + '\n');
process.stdout.write(JSON.stringify({ written: [...Object.keys(expected.files), 'expected.json'] }) + '\n');
