// Shared by the Node.js and browser tests: start `tipcast run` on a free port and wait
// for the address it reports.
import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import { join } from "node:path";

/// require() resolving from server/web, where install-deps.sh installs the npm packages.
export const webRequire = createRequire(join(process.env.TIPCAST_WEB_DIR ?? ".", "package.json"));

export function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exit(1);
}

/// Resolves when `check()` (which may be async) returns a truthy value; rejects after `ms` with `what`.
export function waitFor(what, check, ms = 10000, every = 20) {
  return new Promise((resolve, reject) => {
    const deadline = Date.now() + ms;
    const tick = async () => {
      let v;
      try {
        v = await check();
      } catch (e) {
        return reject(e);
      }
      if (v) return resolve(v);
      if (Date.now() > deadline) return reject(new Error(`timed out waiting for ${what}`));
      setTimeout(tick, every);
    };
    tick();
  });
}

/// Starts tipcast with the server on 127.0.0.1:0; returns {proc, address, stop()}.
export async function startTipcast(binary, args, env = {}) {
  const proc = spawn(binary, [...args, "--listen", "127.0.0.1:0"], {
    env: { ...process.env, ...env },
    stdio: ["ignore", "pipe", "pipe"],
  });
  let err = "";
  proc.stderr.on("data", (d) => (err += d.toString()));
  proc.stdout.on("data", () => {});
  let exited = null;
  proc.on("exit", (code, signal) => (exited = { code, signal }));
  const address = await waitFor("tipcast to report its address", () => {
    if (exited) throw new Error(`tipcast exited early (${JSON.stringify(exited)}): ${err}`);
    const m = err.match(/monitoring on http:\/\/([0-9.]+:[0-9]+)\//);
    return m && m[1];
  });
  const stop = () =>
    new Promise((resolve) => {
      if (exited) return resolve(exited);
      proc.on("exit", (code, signal) => resolve({ code, signal }));
      proc.kill("SIGTERM");
    });
  return { proc, address, stop, stderr: () => err };
}

/// Debian's Chromium through playwright-core, as the browser tests run it: headless, no
/// sandbox (CI runs as root), no background networking; a 1400x900 page whose script
/// errors are collected in `errors`.
export async function openChromiumPage(executablePath) {
  const { chromium } = webRequire("playwright-core");
  const browser = await chromium.launch({
    executablePath,
    headless: true,
    args: ["--no-sandbox", "--disable-background-networking", "--disable-dev-shm-usage", "--no-first-run"],
  });
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  return { browser, page, errors };
}
