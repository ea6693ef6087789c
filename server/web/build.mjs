// Bundles the dashboard: node build.mjs OUTDIR -> OUTDIR/index.html, app.js, app.css.
import { build } from "esbuild";
import { copyFileSync, mkdirSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const outdir = process.argv[2] ?? join(here, "dist");
mkdirSync(outdir, { recursive: true });
await build({
  entryPoints: { app: join(here, "src", "app.js") },
  bundle: true,
  minify: true,
  format: "iife",
  target: ["es2020"],
  outdir,
  logLevel: "warning",
  legalComments: "eof",
});
copyFileSync(join(here, "src", "index.html"), join(outdir, "index.html"));
