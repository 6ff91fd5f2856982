// Validate a .glb with the Khronos glTF validator; print its counts as JSON.
// Usage: NODE_PATH=target/interop-node/node_modules node validate_gltf.js FILE.glb
const validator = require("gltf-validator");
const fs = require("fs");
const path = process.argv[2];
validator
  .validateBytes(new Uint8Array(fs.readFileSync(path)))
  .then((r) => {
    const messages = r.issues.messages
      .filter((m) => m.severity <= 1)
      .slice(0, 10)
      .map((m) => `${m.code}: ${m.message} ${m.pointer || ""}`);
    console.log(
      JSON.stringify({
        errors: r.issues.numErrors,
        warnings: r.issues.numWarnings,
        messages,
      })
    );
  })
  .catch((e) => {
    console.error(String(e));
    process.exit(1);
  });
