// Validates rendered Kubernetes manifests (multi-document YAML on stdin) against the
// Kubernetes OpenAPI schemas bundled in the npm package kubernetes-models (and the
// Prometheus Operator's in @kubernetes-models/prometheus-operator), offline. Run through
// validate-schemas.sh, which installs them and passes their folder as argv[2].
// Checks types, required fields and enums of every object; it does not flag unknown fields
// (the bundled schemas allow them). Exits 1 naming each invalid object.
import { pathToFileURL } from "node:url";
import { readFileSync } from "node:fs";
import path from "node:path";

const modules = path.resolve(process.argv[2], "node_modules");
const label = process.argv[3] || "stdin";
const { parseAllDocuments } = await import(pathToFileURL(path.join(modules, "yaml/dist/index.js")).href);

function moduleFor(apiVersion) {
  if (apiVersion === "monitoring.coreos.com/v1")
    return path.join(modules, "@kubernetes-models/prometheus-operator/monitoring.coreos.com/v1/index.js");
  return path.join(modules, "kubernetes-models", ...apiVersion.split("/"), "index.js");
}

let problems = 0, checked = 0;
for (const doc of parseAllDocuments(readFileSync(0, "utf8"))) {
  const obj = doc.toJS();
  if (!obj) continue;
  const where = `${label}: ${obj.kind}/${obj.metadata?.name}`;
  let Model;
  try {
    Model = (await import(pathToFileURL(moduleFor(String(obj.apiVersion))).href))[obj.kind];
  } catch (e) {
    Model = undefined;
  }
  if (!Model) {
    console.log(`${where}: no schema for ${obj.apiVersion} ${obj.kind}`);
    problems++;
    continue;
  }
  try {
    new Model(obj).validate();
    checked++;
  } catch (e) {
    console.log(`${where}: ${e.message}`);
    problems++;
  }
}
console.log(`${label}: ${checked} object(s) valid, ${problems} problem(s)`);
process.exit(problems ? 1 : 0);
