// validate_json_schema.mjs: validates JSON documents against a JSON Schema (draft 2020-12) with
// ajv in strict mode (but strictRequired), in one process.
//
// Usage:  node validate_json_schema.mjs SCHEMA FILE...
// Output: one JSON object on stdout:
//   {"files": [{"file": path, "valid": bool,
//               "errors": [{"path": instancePath, "keyword", "message"}, ...]}, ...]}
// "errors" lists at most 20 per file. A schema that does not compile, or a file that is not
// JSON, is a failure to run: a message on stderr and status 1.

import { readFileSync } from 'node:fs';
import Ajv2020 from 'ajv/dist/2020.js';

function fail(message) {
	process.stderr.write(`validate_json_schema: ${message}\n`);
	process.exit(1);
}

const [schemaPath, ...files] = process.argv.slice(2);
if (!schemaPath || files.length === 0) fail('usage: node validate_json_schema.mjs SCHEMA FILE...');

function readJson(path) {
	try {
		return JSON.parse(readFileSync(path, 'utf8'));
	} catch (e) {
		fail(`cannot read ${path}: ${e.message}`);
	}
}

// Strict, except strictRequired: "exactly one of frames and keys" is oneOf of {required} branches
// that name properties defined beside the oneOf, which that rule does not see.
const ajv = new Ajv2020({ strict: true, strictRequired: false, allErrors: false });
let validate;
try {
	validate = ajv.compile(readJson(schemaPath));
} catch (e) {
	fail(`${schemaPath}: the schema does not compile: ${e.message}`);
}

const results = files.map((file) => {
	const valid = validate(readJson(file));
	return {
		file,
		valid,
		errors: (validate.errors ?? [])
			.slice(0, 20)
			.map((e) => ({ path: e.instancePath, keyword: e.keyword, message: e.message ?? '' })),
	};
});
process.stdout.write(JSON.stringify({ files: results }) + '\n');
