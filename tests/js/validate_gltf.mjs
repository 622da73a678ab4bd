// validate_gltf.mjs: runs the Khronos glTF validator over glTF files in one process.
//
// Usage:  node validate_gltf.mjs PATH...   (files, or folders searched for *.glb and *.gltf)
// Output: one JSON object on stdout:
//   {"files": [{"file": path, "errors": n, "warnings": n, "infos": n, "hints": n,
//               "messages": [{"code", "severity", "pointer", "message"}, ...]}, ...]}
// "messages" lists errors and warnings only (severity 0 and 1). External resources (a .gltf's
// .bin) are read from beside the file. On a failure to run: a message on stderr and status 1.

import { readFileSync, readdirSync, statSync } from 'node:fs';
import { dirname, extname, join } from 'node:path';
import validator from 'gltf-validator';

function fail(message) {
	process.stderr.write(`validate_gltf: ${message}\n`);
	process.exit(1);
}

const paths = process.argv.slice(2);
if (paths.length === 0) fail('usage: node validate_gltf.mjs PATH...');

const files = [];
for (const path of paths) {
	let stat;
	try {
		stat = statSync(path);
	} catch (e) {
		fail(`cannot read ${path}: ${e.message}`);
	}
	if (stat.isDirectory()) {
		for (const name of readdirSync(path).sort()) {
			if (['.glb', '.gltf'].includes(extname(name).toLowerCase())) files.push(join(path, name));
		}
	} else {
		files.push(path);
	}
}

const results = [];
for (const file of files) {
	const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
		uri: file,
		maxIssues: 0, // no limit
		externalResourceFunction: (uri) =>
			new Promise((resolve, reject) => {
				try {
					resolve(new Uint8Array(readFileSync(join(dirname(file), decodeURIComponent(uri)))));
				} catch (e) {
					reject(e.message);
				}
			}),
	});
	const issues = report.issues;
	results.push({
		file,
		errors: issues.numErrors,
		warnings: issues.numWarnings,
		infos: issues.numInfos,
		hints: issues.numHints,
		messages: issues.messages
			.filter((m) => m.severity <= 1)
			.slice(0, 20)
			.map((m) => ({ code: m.code, severity: m.severity, pointer: m.pointer ?? '', message: m.message })),
	});
}
process.stdout.write(JSON.stringify({ files: results }) + '\n');
