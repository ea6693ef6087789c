// Browser test of the dashboard at full rate (issue 17): Debian's Chromium driven by
// playwright-core against `tipcast run PIPELINE --realtime` (pipelines/default.yaml), the
// page opened 10 s into the run:
//   - the history: within 2 s of opening, the deflection series (truth, estimate,
//     prediction) span at least 8 s of data (the seconds before the page opened);
//   - over the next 10 s none of them has a gap over 50 ms between non-empty buckets, from
//     8 s before opening to the newest data (history and live merged without a hole), even
//     though two of the page's polls are held back 1.5 s (the holes they leave are closed);
//   - no drops: the strip's drop counter (the server's statuses) stays 0, no message is
//     missing from the topics' seq, and no level-2 status;
//   - the camera panel shows a decoded frame (width > 0) with the tracked LED column, and
//     its channel is unsubscribed while the panel is closed;
//   - every panel's y axis follows its data (contains it; not uPlot's empty 0..100), and the
//     velocity of the platform at rest (a flat 0) gets a small range around 0;
//   - the page subscribes to what it shows, not to every channel.
// Prints the page's receive rate and redraw rate as figures. A screenshot is saved as SCREENSHOT.
// Usage: node history_test.mjs TIPCAST_BINARY PIPELINE.yaml CHROMIUM SCREENSHOT.png
import { fail, openChromiumPage, startTipcast, waitFor } from "../node/common.mjs";

const [binary, pipeline, chromiumPath, screenshot] = process.argv.slice(2);
if (!screenshot) fail("usage: history_test.mjs TIPCAST_BINARY PIPELINE CHROMIUM SCREENSHOT");
const OPEN_AT_S = 10; // sim time at which the page opens
const WATCH_S = 10; // how long it is watched
const MAX_GAP_S = 0.05;
const started = Date.now();
const say = (text) => console.log(`${((Date.now() - started) / 1000).toFixed(1)} s ok: ${text}`);

const tipcast = await startTipcast(binary, ["run", pipeline, "--realtime", "--duration", "60"]);
let browser;
const timer = setTimeout(async () => {
  tipcast.proc.kill("SIGKILL");
  fail("test took longer than 100 s");
}, 100000);

const graph = async () => (await fetch(`http://${tipcast.address}/api/graph`)).json();
const DEFLECTION = ["truth", "estimate", "prediction"];
// After the first check, every failure is collected, so that one run shows them all and
// the screenshot is kept.
const problems = [];
const problem = (text) => {
  console.error(`problem: ${text}`);
  problems.push(text);
};

try {
  const chromiumPage = await openChromiumPage(chromiumPath);
  browser = chromiumPage.browser;
  const { page, errors } = chromiumPage;

  // 1. History: the seconds before opening are there at once.
  await waitFor(`the run to reach t = ${OPEN_AT_S} s`, async () => (await graph()).now_s >= OPEN_AT_S, 40000, 50);
  const opened = Date.now();
  await page.goto(`http://${tipcast.address}/`);
  // Span (s) of each deflection series' non-empty buckets, evaluated in the page.
  const spans = `["truth", "estimate", "prediction"].map((s) => {
    const b = window.tipcastDebug ? window.tipcastDebug.bucketTimes(s) : [];
    return b.length ? b[b.length - 1] - b[0] : 0;
  })`;
  let shownAfter = null;
  try {
    await page.waitForFunction(`${spans}.every((s) => s >= 8)`, null, { timeout: Math.max(1, 2000 - (Date.now() - opened)) });
    shownAfter = Date.now() - opened;
  } catch {
    const got = await page.evaluate(`({spans: ${spans}, history: window.tipcast?.history})`);
    problem(`within 2 s of opening the deflection series span ${JSON.stringify(got.spans)} s, want >= 8 s each (history: ${JSON.stringify(got.history)})`);
  }
  const tOpen = await page.evaluate(() => window.tipcast.simTime);
  if (!problems.length) say(`history: ${DEFLECTION.join(", ")} span >= 8 s ${shownAfter} ms after opening at t = ${tOpen.toFixed(2)} s ` +
      `(${JSON.stringify(await page.evaluate(() => window.tipcast.history))})`);

  // 2. Watch for WATCH_S s of wall time. Two of the page's polls are held back 1.5 s on the
  // way to the server, so their answers start after what the page had: it must see the hole
  // and ask back far enough to close it.
  let polls = 0, delayed = 0;
  await page.route("**/api/history*", async (route) => {
    if (++polls % 12 === 0 && delayed < 2) {
      delayed++;
      await new Promise((r) => setTimeout(r, 1500));
    }
    await route.continue();
  });
  const before = await page.evaluate(() => ({ received: window.tipcast.received, draws: window.tipcastDebug.draws, polls: window.tipcast.history.polls ?? 0, at: performance.now() }));
  await new Promise((r) => setTimeout(r, WATCH_S * 1000));
  const r = await page.evaluate(
    ({ names, tOpen }) => {
      const d = window.tipcastDebug, t = window.tipcast;
      const end = Math.min(t.series.truth.last, t.series.estimate.last) - 0.2;
      const from = tOpen - 8;
      const gaps = {};
      for (const n of names) {
        const b = d.bucketTimes(n, from - 1, end + 1);
        let worst = 0, at = null, prev = from;
        for (const x of b) {
          if (x < from) continue;
          if (x > end) break;
          if (x - prev > worst) [worst, at] = [x - prev, prev];
          prev = x;
        }
        if (end - prev > worst) [worst, at] = [end - prev, prev];
        gaps[n] = { worst, at, buckets: b.length };
      }
      return {
        from, end, gaps,
        drops: t.drops, dropText: document.getElementById("drop-count").textContent, seqGaps: t.seqGaps,
        level2: t.statuses.filter((s) => s.level >= 2).map((s) => s.text),
        received: t.received, draws: d.draws, at: performance.now(),
        image: { ...t.image, canvas: document.getElementById("camera-canvas").width },
        ranges: Object.fromEntries(["deflection", "velocity", "accel"].map((p) => [p, { y: d.yRange(p), data: d.dataRange(p) }])),
        topics: d.subscribedTopics(),
        memory: d.memoryBytes(),
        history: { polls: t.history.polls ?? 0, holes: t.history.holes ?? 0 },
        totals: Object.entries(t.series).map(([n, e]) => `${n} ${e.total}`).join(", "),
      };
    },
    { names: DEFLECTION, tOpen },
  );
  const g = await graph();
  const context = `server counters ${JSON.stringify(g.server)}, lateness ${JSON.stringify(g.lateness)}`;
  const seconds = (r.at - before.at) / 1000;
  console.log(`figures: ${((r.received - before.received) / seconds).toFixed(0)} WebSocket messages/s, ` +
              `${((r.history.polls - before.polls) / seconds).toFixed(1)} history polls/s (${r.history.holes} holes), ` +
              `${((r.draws - before.draws) / seconds).toFixed(1)} redraws/s, buckets hold ${(r.memory / 1024).toFixed(0)} KiB, ` +
              `series in the buckets: ${r.totals}`);
  let before_ = problems.length;
  if (r.drops !== 0 || r.dropText !== "0") problem(`the page reports drops: ${r.drops} (strip: ${r.dropText}; ${context})`);
  if (r.seqGaps !== 0) problem(`the page saw ${r.seqGaps} messages missing from the topics' seq (${context})`);
  if (r.level2.length) problem(`the server sent errors: ${r.level2}`);
  if (problems.length === before_) say("no drops, no errors");
  before_ = problems.length;
  if (r.end - tOpen < WATCH_S - 1) problem(`the data reached only t = ${r.end.toFixed(2)} s, ${(r.end - tOpen).toFixed(2)} s after opening (${context})`);
  for (const [n, g] of Object.entries(r.gaps)) {
    if (g.worst > MAX_GAP_S) problem(`${n}: a gap of ${(g.worst * 1e3).toFixed(0)} ms after t = ${g.at.toFixed(3)} s (checked ${r.from.toFixed(2)} to ${r.end.toFixed(2)} s; ${context})`);
  }
  if (delayed < 2 || r.history.holes < 1) problem(`the held-back polls left no hole to close (${delayed} held back, ${r.history.holes} holes seen)`);
  if (problems.length === before_) say(`no gap over ${MAX_GAP_S * 1e3} ms in ${DEFLECTION.join(", ")} from t = ${r.from.toFixed(2)} to ${r.end.toFixed(2)} s ` +
      `(worst ${Object.entries(r.gaps).map(([n, g]) => `${n} ${(g.worst * 1e3).toFixed(1)} ms`).join(", ")}; ` +
      `${r.history.holes} holes from ${delayed} polls held back 1.5 s, closed)`);

  before_ = problems.length;
  for (const [p, { y, data }] of Object.entries(r.ranges)) {
    if (!data) {
      problem(`panel ${p} draws nothing`);
      continue;
    }
    if (y[0] === 0 && y[1] === 100) problem(`panel ${p} has the empty 0..100 axis`);
    if (!(y[0] <= data[0] && data[1] <= y[1])) problem(`panel ${p}: axis ${y} does not contain its data ${data}`);
    if (y[1] - y[0] > 4 * Math.max(data[1] - data[0], 0.01)) problem(`panel ${p}: axis ${y} does not follow its data ${data}`);
  }
  if (problems.length === before_) say(`axes follow the data: ${JSON.stringify(r.ranges)}`);
  // The platform at rest (the step ends at 11 s): over the last 5 s the velocity is a flat
  // 0, which uPlot's own range makes 0..100 with the line hidden on the bottom edge.
  await page.selectOption("#window-select", "5");
  await page.waitForFunction(() => window.tipcastDebug.window().windowS === 5, null, { timeout: 5000 });
  await page.waitForTimeout(300);
  const rest = await page.evaluate(() => ({ y: window.tipcastDebug.yRange("velocity"), data: window.tipcastDebug.dataRange("velocity") }));
  if (!rest.data || Math.abs(rest.data[0]) > 1e-6 || Math.abs(rest.data[1]) > 1e-6) problem(`the velocity over the last 5 s is ${JSON.stringify(rest.data)}, not the flat 0 of a platform at rest`);
  else if (!(rest.y[0] < 0 && rest.y[1] > 0 && rest.y[1] - rest.y[0] <= 0.05)) problem(`the velocity at rest (0 m/s) gets the axis ${rest.y}, want a small range around 0`);
  else say(`the velocity at rest has the axis ${rest.y.map((v) => v.toFixed(4)).join("..")} m/s`);
  await page.selectOption("#window-select", "30");

  const unexpected = r.topics.filter((t) => !/^\/(rig\/truth|fusion\/estimate|predictor\/prediction|accel\/accel|eval\w*\/rmse|runtime\/events|rig\/camera|camera\/column)$/.test(t));
  if (unexpected.length) problem(`the page subscribes to channels it does not show: ${unexpected}`);
  else say(`subscribed to ${r.topics.join(", ")}`);

  const imageShown = await page
    .waitForFunction(() => window.tipcast.image.frames > 0 && window.tipcast.image.width > 0 && window.tipcast.image.column !== null, null, { timeout: 10000 })
    .then(() => true, () => false);
  const image = await page.evaluate(() => ({ ...window.tipcast.image, info: document.getElementById("camera-info").textContent }));
  if (!imageShown) problem(`no camera frame with the LED column: ${JSON.stringify(image)}`);
  else say(`camera: ${image.frames} frames of ${image.topic}, ${image.width}x${image.height}, LED column ${image.column.toFixed(1)} px`);

  // The image channel is subscribed only while the camera panel is open.
  await page.locator("#camera-box summary").click({ position: { x: 5, y: 5 } });
  const closed = await page
    .waitForFunction(() => !window.tipcastDebug.subscribedTopics().includes(window.tipcast.image.topic), null, { timeout: 5000 })
    .then(() => true, () => false);
  const framesClosed = await page.evaluate(() => window.tipcast.image.frames);
  await page.waitForTimeout(1000);
  const framesLater = await page.evaluate(() => window.tipcast.image.frames);
  if (!closed || framesLater > framesClosed + 1) problem(`the camera panel closed, the page still gets frames (${framesClosed} -> ${framesLater}; subscribed: ${closed ? "no" : "yes"})`);
  await page.locator("#camera-box summary").click({ position: { x: 5, y: 5 } });
  const reopened = await page
    .waitForFunction((n) => window.tipcast.image.frames > n && window.tipcast.image.column !== null, framesLater, { timeout: 5000 })
    .then(() => true, () => false);
  if (!reopened) problem("the camera panel opened again, no new frame with the LED column");
  if (closed && reopened && framesLater <= framesClosed + 1) say(`camera unsubscribed while its panel is closed (${framesClosed} -> ${framesLater} frames in 1 s), frames again once opened`);

  if (errors.length) problem(`page errors: ${errors}`);
  await page.screenshot({ path: screenshot, timeout: 20000 });
  say(`screenshot ${screenshot}`);
  await browser.close();
  await tipcast.stop();
  clearTimeout(timer);
  if (problems.length) fail(`${problems.length} problems:\n  ${problems.join("\n  ")}`);
  console.log("PASS");
} catch (e) {
  if (browser) await browser.close().catch(() => {});
  await tipcast.stop();
  fail(`${e.message}\n--- tipcast stderr ---\n${tipcast.stderr().slice(-3000)}`);
}
