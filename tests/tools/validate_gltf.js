// Validates a glTF/GLB file with the Khronos glTF-Validator (npm package gltf-validator).
// usage: node validate_gltf.js FILE   (GLTF_VALIDATOR: path of the installed package)
// Prints the validator's issue counts and messages as JSON; exit 0 when there is no error.
const fs = require('fs');
const path = require('path');
const validator = require(process.env.GLTF_VALIDATOR || 'gltf-validator');

const file = process.argv[2];
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {
  uri: path.basename(file),
  externalResourceFunction: (uri) => Promise.reject(new Error('external resource ' + uri)),
}).then((report) => {
  const issues = report.issues;
  console.log(JSON.stringify({
    errors: issues.numErrors, warnings: issues.numWarnings, infos: issues.numInfos,
    messages: issues.messages.slice(0, 20),
  }));
  process.exit(issues.numErrors === 0 ? 0 : 1);
}).catch((e) => {
  console.log(JSON.stringify({errors: -1, exception: String(e)}));
  process.exit(2);
});
