// Validate a .gltf / .glb with the Khronos glTF-Validator (npm gltf-validator, vendored:
// tests/vendor/gltf-validator-2.0.0-dev.3.10) and print its report's counts and messages as
// JSON. Used by tests/test_export_babylon.py.
import { readFileSync } from 'node:fs';
import validator from '../vendor/gltf-validator-2.0.0-dev.3.10/index.js';

const report = await validator.validateBytes(new Uint8Array(readFileSync(process.argv[2])));
console.log(JSON.stringify({
  version: report.validatorVersion,
  errors: report.issues.numErrors, warnings: report.issues.numWarnings,
  infos: report.issues.numInfos, hints: report.issues.numHints,
  messages: report.issues.messages.map((m) => ({ code: m.code, severity: m.severity,
                                                 pointer: m.pointer })),
}));
