// Validates a glTF/GLB file with Khronos' glTF validator (npm gltf-validator).
// Prints the report's counts; exits 0 when it has no error, 1 otherwise.
const fs = require('fs');
const validator = require('gltf-validator');
const data = new Uint8Array(fs.readFileSync(process.argv[2]));
validator.validateBytes(data)
    .then((report) => {
      console.log(JSON.stringify({
        errors: report.issues.numErrors,
        warnings: report.issues.numWarnings,
        messages: report.issues.messages.slice(0, 10),
      }));
      process.exit(report.issues.numErrors === 0 ? 0 : 1);
    })
    .catch((e) => {
      console.error(String(e));
      process.exit(2);
    });
