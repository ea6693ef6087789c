// Browser test of the dashboard: Debian's Chromium driven by playwright-core (headless,
// --no-sandbox, no background networking) against `tipcast run PIPELINE`:
//   - the page loads and connects;
//   - without /api/history (answered 404 here) the plotted series are subscribed live;
//   - the plots fill with data (truth, estimate, prediction) and the node table fills;
//   - the switch works end to end: the fusion type select (when the pipeline has
//     /fusion/type, asking for the token) or else the fusion's runtime gain in the
//     parameter table, after giving the token; /api/graph must show the new value.
// A screenshot is saved as SCREENSHOT.
// Usage: node dashboard_test.mjs TIPCAST_BINARY PIPELINE.yaml CHROMIUM SCREENSHOT.png
import { fail, openChromiumPage, startTipcast, waitFor } from "../node/common.mjs";

const [binary, pipeline, chromiumPath, screenshot] = process.argv.slice(2);
if (!screenshot) fail("usage: dashboard_test.mjs TIPCAST_BINARY PIPELINE CHROMIUM SCREENSHOT");
const TOKEN = "browser-test-token";
const started = Date.now();
const say = (text) => console.log(`${((Date.now() - started) / 1000).toFixed(1)} s ok: ${text}`);

const tipcast = await startTipcast(binary, ["run", pipeline, "--realtime", "--duration", "120", "--token", TOKEN]);
let browser;
const timer = setTimeout(async () => {
  tipcast.proc.kill("SIGKILL");
  fail("test took longer than 100 s");
}, 100000);

async function graphValue(path) {
  const g = await (await fetch(`http://${tipcast.address}/api/graph`)).json();
  for (const n of g.nodes) for (const p of n.params) if (p.path === path) return p.value;
  return undefined;
}

try {
  const chromiumPage = await openChromiumPage(chromiumPath);
  browser = chromiumPage.browser;
  const { page, errors } = chromiumPage;
  // As against a server without history: the page falls back to subscribing to the plotted
  // series over the WebSocket (history_test.mjs covers the history path).
  await page.route("**/api/history*", (route) => route.fulfill({ status: 404, contentType: "text/plain", body: "not found" }));
  await page.goto(`http://${tipcast.address}/`);
  await page.waitForFunction(() => window.tipcast?.connection === "connected", null, { timeout: 20000 });
  say("page loaded and connected");

  await page.waitForFunction(
    () => ["truth", "estimate", "prediction"].every((s) => window.tipcast.series[s].total > 200),
    null,
    { timeout: 20000 },
  );
  await page.waitForFunction(() => document.querySelectorAll("#nodes tbody tr").length >= 4, null, { timeout: 10000 });
  await page.waitForFunction(() => document.querySelectorAll("#metrics tbody tr").length >= 1, null, { timeout: 10000 });
  const canvases = await page.locator("#plots canvas").count();
  if (canvases < 2) fail(`only ${canvases} plot canvases`);
  const mode = await page.evaluate(() => window.tipcast.history);
  if (mode.state !== "unavailable" || mode.status !== 404) fail(`the page's history state is ${JSON.stringify(mode)}, want unavailable (404)`);
  say("plots (live, no history), node table and metrics filled");

  const hasType = await page.evaluate(() => window.tipcast.parameters.has("/fusion/type"));
  if (hasType) {
    page.once("dialog", (d) => d.accept(TOKEN));
    await page.selectOption("#type-select", "3");
    await waitFor("/fusion/type = 3 in /api/graph", async () => (await graphValue("/fusion/type")) === 3, 20000, 100);
    await page.waitForFunction(() => window.tipcast.parameters.get("/fusion/type") === 3, null, { timeout: 10000 });
    say("fusion type switched 4 -> 3 from the page");
  } else {
    await page.fill("#token", TOKEN);
    await page.click("#token-form button");
    await page.waitForFunction(() => window.tipcast.connection === "connected" && window.tipcast.canWrite, null, { timeout: 20000 });
    await page.locator("details#params-box summary").click();
    const row = page.locator('#params tr[data-name="/fusion/gain"]');
    await row.waitFor({ timeout: 10000 });
    await row.locator("input").fill("2.5");
    await row.locator("button").click();
    const deadline = Date.now() + 20000;
    while ((await graphValue("/fusion/gain")) !== 2.5) {
      if (Date.now() > deadline) fail("/fusion/gain did not become 2.5");
      await new Promise((r) => setTimeout(r, 100));
    }
    await page.waitForFunction(() => window.tipcast.parameters.get("/fusion/gain") === 2.5, null, { timeout: 10000 });
    say("/fusion/gain switched 1 -> 2.5 from the page");
  }
  const refused = await page.evaluate(() => window.tipcast.statuses.filter((s) => s.level === 2).map((s) => s.text));
  if (refused.length) fail(`the server refused: ${refused}`);
  if (errors.length) fail(`page errors: ${errors}`);
  await page.screenshot({ path: screenshot, timeout: 20000 });
  say(`screenshot ${screenshot}`);
  await browser.close();
  await tipcast.stop();
  clearTimeout(timer);
  console.log("PASS");
} catch (e) {
  if (browser) await browser.close().catch(() => {});
  await tipcast.stop();
  fail(`${e.message}\n--- tipcast stderr ---\n${tipcast.stderr().slice(-3000)}`);
}
