// tipcast's live dashboard: a Foxglove WebSocket client (@foxglove/ws-protocol) drawing
// uPlot charts of the rig's truth, the fusion's estimate, the prediction at its target
// time, the platform velocity and the tip accelerometer; the live camera image with the
// tracked LED column; the eval nodes' running RMSE, the node table (GET /api/graph), a
// status strip of counters, and controls for runtime parameters.
//
// It subscribes only to what it shows. Every message goes into a fixed ring of time buckets
// (Envelope: min and max per field per BUCKET_S of capture time, the shape of
// GET /api/history), so a message costs one bucket update whatever its rate, and memory is
// bounded by the window, not by the rate. Drawing merges the buckets of each pixel column
// into one min..max band plus a line through the mid-points: no aliasing at 11 kHz, and a
// column without data is a gap, never a straight line across it. On connecting, the last
// WINDOW_S seconds come from GET /api/history and are merged into the same buckets.
import "uplot/dist/uPlot.min.css";
import "./style.css";
import uPlot from "uplot";
import { FoxgloveClient } from "@foxglove/ws-protocol";
import { BUCKET_S, Envelope, WINDOW_S } from "./envelope.mjs";

const REDRAW_MS = 66;

/// What the page shows, exposed for the browser test as window.tipcast.
const state = {
  connection: "connecting",
  canWrite: false,
  channels: new Map(), // subscription id -> channel with its role
  parameters: new Map(), // "/node/param" -> value
  series: {
    truth: new Envelope(["tip_w", "base_v"]),
    estimate: new Envelope(["value"]),
    prediction: new Envelope(["value", "t_target"], BUCKET_S, "t_target"),
    accel: new Envelope(["x"]),
  },
  received: 0,
  drops: 0, // messages the server dropped for this page ("client too slow" statuses)
  seqGaps: 0, // messages missing from the per-topic seq of what arrived (image channels skip by design)
  errors: 0, // level-2 statuses
  statuses: [], // the last 100 statuses, {level, text}
  metrics: {},
  simTime: 0,
  history: { state: "waiting" },
  image: { topic: null, frames: 0, skipped: 0, width: 0, height: 0, column: null },
};
window.tipcast = state;
/// For the browser test: bucket times of a series, the window, the memory held.
window.tipcastDebug = {
  bucketTimes: (name, t0, t1) => state.series[name].bucketTimes(t0, t1),
  window: () => ({ ...view }),
  memoryBytes: () => Object.values(state.series).reduce((s, e) => s + e.bytes(), 0),
  yRange: (panel) => {
    const s = panels[panel].plot.scales.y;
    return [s.min, s.max];
  },
  /// [min, max] of what a panel draws now (null when empty).
  dataRange: (panel) => {
    const vals = panels[panel].plot.data.slice(1).flat().filter((v) => v !== null);
    return vals.length ? vals.reduce(([lo, hi], v) => [Math.min(lo, v), Math.max(hi, v)], [Infinity, -Infinity]) : null;
  },
  subscribedTopics: () => [...state.channels.values()].map((ch) => ch.topic),
  draws: 0,
};

const el = (id) => document.getElementById(id);
const decoder = new TextDecoder();

function setConnection(s) {
  state.connection = s;
  const e = el("conn-state");
  e.textContent = s;
  e.className = `state state-${s}`;
}

// --- the status strip: one line per kind of news, never a growing list ----------------------

function onStatus(level, text) {
  state.statuses.push({ level, text });
  if (state.statuses.length > 100) state.statuses.shift();
  const dropped = /client too slow: dropped (\d+)/.exec(text);
  if (dropped) {
    state.drops += Number(dropped[1]);
    el("drop-count").textContent = String(state.drops);
    el("drops").className = "bad";
    el("drops").title = text;
    return;
  }
  if (level >= 2) {
    state.errors++;
    el("error-count").textContent = String(state.errors);
    el("error-line").textContent = text;
    el("errors").className = "bad";
    return;
  }
  el("status-line").textContent = text;
  el("status-line").className = level === 1 ? "warn" : "";
}

let receivedAtLastSecond = 0;
setInterval(() => {
  el("rate").textContent = String(state.received - receivedAtLastSecond);
  receivedAtLastSecond = state.received;
}, 1000);

// --- the charts ------------------------------------------------------------------------

/// y range over the visible data, padded; at least minSpan wide (a constant signal, such as
/// a platform at rest, is a line in the middle of a small range, not uPlot's 0..100).
function yRange(minSpan) {
  return (u, dmin, dmax) => {
    if (dmin === null || dmax === null || !isFinite(dmin) || !isFinite(dmax)) return [-minSpan / 2, minSpan / 2];
    let lo = dmin, hi = dmax;
    const pad = (hi - lo) * 0.06;
    lo -= pad;
    hi += pad;
    if (hi - lo < minSpan) {
      const mid = (lo + hi) / 2;
      lo = mid - minSpan / 2;
      hi = mid + minSpan / 2;
    }
    return [lo, hi];
  };
}

const view = { t0: 0, t1: WINDOW_S, windowS: WINDOW_S };
const HEIGHT = 210;

/// A panel of signals, each drawn as a min..max band and a mid-point line.
/// signals: [{label, color, series, field, scale}]
function makePanel(box, target, legend, unit, minSpan, signals) {
  const series = [{ label: "t" }];
  const bands = [];
  for (const s of signals) {
    const base = series.length;
    const edge = { stroke: s.color + "66", width: 1, points: { show: false }, spanGaps: false };
    series.push({ label: `${s.label} min`, ...edge }, { label: `${s.label} max`, ...edge });
    series.push({ label: s.label, stroke: s.color, width: 1.25, points: { show: false }, spanGaps: false });
    bands.push({ series: [base + 1, base], fill: s.color + "40" });
  }
  const width = () => Math.max(300, target.parentElement.clientWidth - 10);
  const plot = new uPlot(
    {
      width: width(),
      height: HEIGHT,
      series,
      bands,
      legend: { show: false },
      scales: { x: { time: false, range: () => [view.t0, view.t1] }, y: { range: yRange(minSpan) } },
      axes: [{ label: "t (s)", labelSize: 20, size: 36 }, { label: unit, labelSize: 20, size: 60 }],
    },
    [[], ...series.slice(1).map(() => [])],
    target,
  );
  legend.replaceChildren(
    ...signals.map((s) => {
      const span = document.createElement("span");
      const i = document.createElement("i");
      i.style.background = s.color;
      span.append(i, s.label);
      return span;
    }),
  );
  const panel = { box, target, plot, signals, width };
  window.addEventListener("resize", () => plot.setSize({ width: width(), height: HEIGHT }));
  return panel;
}

const S = state.series;
const panels = {
  deflection: makePanel(el("plot-deflection-box"), el("plot-deflection"), el("legend-deflection"), "mm", 0.05, [
    { label: "truth", color: "#222222", series: S.truth, field: 0, scale: 1000 },
    { label: "estimate", color: "#1f77b4", series: S.estimate, field: 0, scale: 1000 },
    { label: "prediction at its target time", color: "#d62728", series: S.prediction, field: 0, scale: 1000 },
  ]),
  velocity: makePanel(el("plot-velocity-box"), el("plot-velocity"), el("legend-velocity"), "m/s", 0.01, [
    { label: "base_v (truth)", color: "#2ca02c", series: S.truth, field: 1, scale: 1 },
  ]),
  accel: makePanel(el("plot-accel-box"), el("plot-accel"), el("legend-accel"), "", 0.01, [
    { label: "x", color: "#9467bd", series: S.accel, field: 0, scale: 1 },
  ]),
};

function drawPanel(p) {
  if (p.box.hidden) return;
  const w = p.width();
  if (Math.abs(p.plot.width - w) > 1) p.plot.setSize({ width: w, height: HEIGHT });
  const span = view.t1 - view.t0;
  const bucketS = p.signals[0].series.w;
  // One column per CSS pixel of the plotting area, but never narrower than a bucket (an
  // interval at least a bucket wide always holds a bucket's middle: no spurious gaps).
  const plotPx = Math.max(50, Math.round(p.plot.bbox.width / (window.devicePixelRatio || 1)));
  const ncol = Math.max(10, Math.min(plotPx, Math.floor(span / bucketS) - 1));
  const cw = span / ncol;
  const xs = new Array(ncol);
  for (let c = 0; c < ncol; c++) xs[c] = view.t0 + (c + 0.5) * cw;
  const data = [xs];
  for (const s of p.signals) {
    const lo = new Array(ncol).fill(null), hi = new Array(ncol).fill(null);
    s.series.columns(s.field, view.t0, cw, s.scale, lo, hi);
    const mid = lo.map((l, c) => (l === null ? null : (l + hi[c]) / 2));
    data.push(lo, hi, mid);
  }
  p.plot.setData(data);
}

let lastDraw = 0;
function redraw(now) {
  requestAnimationFrame(redraw);
  if (now - lastDraw < REDRAW_MS) return;
  lastDraw = now;
  // The window ends at the newest data (predictions reach their horizon past "now").
  let tEnd = -Infinity;
  for (const s of Object.values(state.series)) tEnd = Math.max(tEnd, s.drawnEnd());
  if (!isFinite(tEnd)) return;
  view.windowS = Number(el("window-select").value) || WINDOW_S;
  // Until the run is a window long the axis spans its start to now, so the data fill it.
  view.t0 = Math.max(0, tEnd - view.windowS);
  view.t1 = Math.max(tEnd, view.t0 + 0.5);
  for (const p of Object.values(panels)) drawPanel(p);
  window.tipcastDebug.draws++;
  el("sim-time").textContent = `t = ${state.simTime.toFixed(2)} s${state.graph && !state.graph.running ? " (run ended)" : ""}`;
}
requestAnimationFrame(redraw);
// A hidden tab gets no animation frames; the buckets keep filling and drawing resumes with it.

// --- choosing what to subscribe to from the advertised channels ---------------------------

/// Maps a channel to what it feeds, by message type and the shipped pipelines' node names (rig,
/// fusion, predictor, eval; docs/pipeline-file.md#the-shipped-pipelines), so the page works
/// for the main pipeline and for others.
function roleOf(ch, all) {
  const type = ch.schemaName.replace(/^tipcast\./, "");
  const node = ch.topic.split("/")[1] ?? "";
  const has = (topic) => all.some((c) => c.topic === topic);
  if (type === "truth") return all.find((c) => c.schemaName.endsWith("truth")) === ch ? "truth" : null;
  if (type === "estimate" && node.startsWith("fusion")) return "estimate";
  if (type === "prediction" && node.startsWith("predictor")) return "prediction";
  // The calibrated accelerometer (m/s^2) when there is one, else the rig's raw one (V).
  if (type === "vector3" && ch.topic === "/accel/accel") return "accel";
  if (type === "vector3" && ch.topic === "/rig/accel" && !has("/accel/accel")) return "accel";
  if (type === "scalar" && ch.topic.endsWith("/rmse") && node.startsWith("eval")) return "rmse";
  if (type === "scalar" && ch.topic === "/rig/out" && !all.some((c) => c.schemaName.endsWith("truth"))) return "truth-scalar";
  if (type === "scalar" && ch.topic === "/fusion/out") return "estimate-scalar";
  if (type === "scalar" && ch.topic === "/predictor/out") return "prediction-scalar";
  if (type === "event") return "events";
  if (ch.schemaName === "foxglove.CompressedImage" || type === "image") return "image";
  return null;
}

/// For history: which store a role fills, and its fields' names in the message/history.
const FEEDS = {
  truth: { series: "truth", source: ["tip_w", "base_v"] },
  "truth-scalar": { series: "truth", source: ["value", null] },
  estimate: { series: "estimate", source: ["value"] },
  "estimate-scalar": { series: "estimate", source: ["value"] },
  prediction: { series: "prediction", source: ["value", "t_target"] },
  "prediction-scalar": { series: "prediction", source: ["value", "t"] },
  accel: { series: "accel", source: ["x"] },
};

function handleMessage(ch, msg) {
  state.received++;
  // The page's own drop count: every channel but images has a gap-free seq for a client
  // that keeps up, so a jump counts the messages lost whatever the server said.
  const seq = msg.seq;
  if (ch.lastSeq !== undefined && seq > ch.lastSeq + 1 && ch.role !== "image") {
    state.seqGaps += seq - ch.lastSeq - 1;
    el("seq-gaps").textContent = String(state.seqGaps);
    el("drops").className = "bad";
  }
  ch.lastSeq = seq;
  const t = msg.t;
  if (typeof t === "number" && t > state.simTime) state.simTime = t;
  let i;
  switch (ch.role) {
    case "truth":
      if ((i = S.truth.slot(t)) >= 0) {
        S.truth.put(0, i, msg.tip_w);
        S.truth.put(1, i, msg.base_v);
      }
      break;
    case "truth-scalar":
      if ((i = S.truth.slot(t)) >= 0) S.truth.put(0, i, msg.value);
      break;
    case "estimate":
    case "estimate-scalar":
      if ((i = S.estimate.slot(t)) >= 0) S.estimate.put(0, i, msg.value);
      break;
    case "prediction":
      if ((i = S.prediction.slot(t)) >= 0) {
        S.prediction.put(0, i, msg.value);
        S.prediction.put(1, i, msg.t_target);
      }
      break;
    case "prediction-scalar": // already retimed to its target time
      if ((i = S.prediction.slot(t)) >= 0) {
        S.prediction.put(0, i, msg.value);
        S.prediction.put(1, i, t);
      }
      break;
    case "accel":
      if ((i = S.accel.slot(t)) >= 0) S.accel.put(0, i, msg.x);
      break;
    case "rmse":
      state.metrics[ch.node] = { rmse: msg.value, t };
      break;
    case "events":
      if (msg.text) el("status-line").textContent = `event: ${msg.text}`;
      break;
    case "image":
      onImage(ch, msg);
      break;
    case "column":
      camera.columns.push([t, msg.value]);
      if (camera.columns.length > 240) camera.columns.splice(0, 120);
      break;
  }
}

function drawMetrics() {
  const body = el("metrics").tBodies[0];
  body.replaceChildren();
  for (const [name, m] of Object.entries(state.metrics)) {
    const row = body.insertRow();
    for (const text of [name, (m.rmse * 1e3).toFixed(3), m.t.toFixed(1)]) row.insertCell().textContent = text;
  }
}
setInterval(drawMetrics, 500);

// --- the series: history buckets polled, or live messages ----------------------------------

// Why the plotted series are not WebSocket subscriptions when the server has a history:
// Chromium delivers each WebSocket message to the page as its own event, and on the 2-core
// build machine (under load) it takes about 6,000 small messages a second (measured with a
// bare page and a plain ws server blasting 160-byte frames; 8 kB frames: 2,000/s, i.e. it
// is per message, not per byte), while the deflection, velocity and accelerometer series of
// default.yaml are 35,000 messages a second; a Node.js client takes all 35,000 from the same
// server. So the page asks the server for what it draws, the 10 ms min/max buckets of
// GET /api/history, ten times a second for the seconds since its last answer, and merges
// them (repeated and partial buckets merge exactly, see Envelope.mergeHistory): the cost no
// longer depends on the message rate, nothing is dropped and there is no gap. Against a
// server without /api/history (404, or history off) the page subscribes to the series over
// the WebSocket instead and counts a bucket update per message.
const POLL_MS = 100;

/// The plotted channels ([channel with a FEEDS role]): the whole window once, then polls.
async function startSeries(c, entries) {
  const h = state.history;
  const setText = (text) => (el("history-state").textContent = `history: ${text}`);
  if (!entries.length) return;
  Object.assign(h, { state: "loading", polls: 0, holes: 0, rate: 1 });
  setText("loading");
  let topics = entries.map((ch) => ch.topic).join(",");
  const get = async (seconds) => {
    const r = await fetch(`/api/history?topics=${encodeURIComponent(topics)}&seconds=${seconds.toFixed(3)}`, { cache: "no-store" });
    if (!r.ok) return { status: r.status };
    return { h: await r.json(), at: performance.now() };
  };
  let first;
  try {
    first = await get(WINDOW_S);
  } catch (e) {
    first = { status: String(e) };
  }
  if (client !== c) return;
  if (!first.h || !(first.h.window_s > 0)) {
    // No history: the series come live over the WebSocket.
    Object.assign(h, { state: "unavailable", status: first.status ?? "off" });
    setText(`none (${first.status ? `HTTP ${first.status}` : "off"}), live`);
    for (const ch of entries) state.channels.set(c.subscribe(ch.id), ch);
    return;
  }
  // A topic the history does not keep comes live.
  const unknown = new Set(first.h.unknown ?? []);
  for (const ch of entries.filter((e) => unknown.has(e.topic))) state.channels.set(c.subscribe(ch.id), ch);
  entries = entries.filter((e) => !unknown.has(e.topic));
  topics = entries.map((ch) => ch.topic).join(",");
  // covered[topic]: the start of the newest bucket received with nothing missing before it
  // (that bucket was likely still filling; asked for again, it comes whole). An answer for
  // `seconds` lists the whole buckets back from the server's newest (at most its now), at
  // least floor(seconds / bucket_s) of them; it continues ours when that reaches back to the
  // oldest topic's covered bucket. Otherwise a hole is left and the next poll asks back
  // that far again, while the server still holds it.
  const covered = new Map();
  const merge = (resp, seconds) => {
    const w = resp.h.bucket_s;
    let newest = Math.floor(resp.h.now_s / w + 1e-9) * w;
    for (const ch of entries) {
      const th = resp.h.topics?.[ch.topic];
      if (!th || !th.t.length) continue;
      S[FEEDS[ch.role].series].mergeHistory(th, w, FEEDS[ch.role].source);
      newest = Math.max(newest, th.t[th.t.length - 1]);
    }
    const reaches = newest - (Math.floor(seconds / w + 1e-9) - 1) * w;
    if (seconds < resp.h.window_s && covered.size && reaches > Math.min(...covered.values()) + 1e-9) return false;
    // A topic without a bucket in an answer that reached back to its last one published
    // nothing since: it is covered up to the newest bucket.
    for (const ch of entries) {
      const th = resp.h.topics?.[ch.topic];
      covered.set(ch.topic, th && th.t.length ? th.t[th.t.length - 1] : newest);
    }
    return true;
  };
  const coveredFrom = () => Math.min(...covered.values());
  merge(first, WINDOW_S);
  let latest = first;
  Object.assign(h, { state: "loaded", window_s: first.h.window_s, bucket_s: first.h.bucket_s, now_s: first.h.now_s, buckets: entries.reduce((n, ch) => n + (first.h.topics?.[ch.topic]?.t.length ?? 0), 0) });
  setText(`${first.h.window_s} s loaded, polled`);
  while (client === c) {
    await new Promise((r) => setTimeout(r, POLL_MS));
    if (client !== c) return;
    // Ask back to the oldest topic's last bucket: the server's time since its last answer
    // (its clock runs at `rate` s per wall second, measured) plus that, with a margin.
    const behind = covered.size ? Math.max(0, latest.h.now_s - coveredFrom()) : first.h.window_s;
    const since = behind + (h.rate * (performance.now() - latest.at)) / 1000;
    const seconds = Math.min(first.h.window_s, since * 2 + 0.25);
    let resp;
    try {
      resp = await get(seconds);
    } catch {
      continue; // the server is gone or busy; the next poll asks for more
    }
    if (client !== c || !resp.h) continue;
    if (!merge(resp, seconds)) h.holes++;
    const dt = (resp.at - latest.at) / 1000;
    if (dt > 0.02) h.rate = 0.7 * h.rate + 0.3 * Math.max(0, (resp.h.now_s - latest.h.now_s) / dt);
    latest = resp;
    h.polls++;
    h.now_s = resp.h.now_s;
  }
}

// --- the camera ------------------------------------------------------------------------------

const camera = {
  channels: [], // advertised image channels
  columnChannel: new Map(), // image topic -> its tracker's column channel
  sub: null, // {imageSub, columnSub, topic}
  busy: false,
  pending: null,
  columns: [], // [t, column px] of the tracked LED
  visible: true,
};

/// Subscribes to the chosen image channel (and its tracker's column) only while the camera
/// panel is open and on screen.
function updateCameraSubscription() {
  const c = client;
  if (!c || state.connection !== "connected") return;
  const box = el("camera-box");
  const topic = el("camera-select").value;
  const want = camera.channels.length && box.open && !box.hidden && camera.visible && document.visibilityState === "visible";
  if (camera.sub && (!want || camera.sub.topic !== topic)) {
    c.unsubscribe(camera.sub.imageSub);
    state.channels.delete(camera.sub.imageSub);
    if (camera.sub.columnSub !== null) {
      c.unsubscribe(camera.sub.columnSub);
      state.channels.delete(camera.sub.columnSub);
    }
    camera.sub = null;
    camera.columns = [];
  }
  if (want && !camera.sub) {
    const ch = camera.channels.find((x) => x.topic === topic) ?? camera.channels[0];
    const imageSub = c.subscribe(ch.id);
    state.channels.set(imageSub, { ...ch, role: "image" });
    const col = camera.columnChannel.get(ch.topic);
    let columnSub = null;
    if (col) {
      columnSub = c.subscribe(col.id);
      state.channels.set(columnSub, { ...col, role: "column" });
    }
    camera.sub = { imageSub, columnSub, topic: ch.topic };
    state.image.topic = ch.topic;
  }
}
el("camera-box").addEventListener("toggle", updateCameraSubscription);
el("camera-select").addEventListener("change", updateCameraSubscription);
document.addEventListener("visibilitychange", updateCameraSubscription);
new IntersectionObserver((entries) => {
  camera.visible = entries.some((e) => e.isIntersecting);
  updateCameraSubscription();
}).observe(el("camera-box"));

/// The tracker's column nearest in capture time to the frame's (the tracker works on the
/// frame, so its message has the frame's t).
function columnFor(t) {
  let best = null, bestDt = 0.05;
  for (const [tc, x] of camera.columns) {
    const dt = Math.abs(tc - t);
    if (dt <= bestDt) {
      best = x;
      bestDt = dt;
    }
  }
  return best;
}

function onImage(ch, msg) {
  if (!msg.data) {
    el("camera-info").textContent = `${msg.width ?? "?"}×${msg.height ?? "?"}, no image data on this channel`;
    return;
  }
  if (camera.busy) {
    if (camera.pending) state.image.skipped++;
    camera.pending = msg; // decode only the newest frame once the current one is drawn
    return;
  }
  decodeFrame(msg);
}

async function decodeFrame(msg) {
  camera.busy = true;
  try {
    const img = new Image();
    img.src = `data:image/${msg.format === "jpeg" ? "jpeg" : "png"};base64,${msg.data}`;
    await img.decode();
    const canvas = el("camera-canvas");
    if (canvas.width !== img.naturalWidth || canvas.height !== img.naturalHeight) {
      canvas.width = img.naturalWidth;
      canvas.height = img.naturalHeight;
    }
    const g = canvas.getContext("2d");
    g.drawImage(img, 0, 0);
    // The LED column is sub-pixel with pixel i's centre at i, hence + 0.5 in canvas units.
    const column = columnFor(msg.t);
    if (column !== null) {
      g.strokeStyle = "#ff1744";
      g.lineWidth = Math.max(1, canvas.width / 320);
      g.beginPath();
      g.moveTo(column + 0.5, 0);
      g.lineTo(column + 0.5, canvas.height);
      g.stroke();
    }
    Object.assign(state.image, { frames: state.image.frames + 1, width: img.naturalWidth, height: img.naturalHeight, column, t: msg.t });
    el("camera-info").textContent =
      `${img.naturalWidth}×${img.naturalHeight} at t = ${msg.t.toFixed(2)} s` + (column !== null ? `, LED column ${column.toFixed(1)} px` : "");
  } catch (e) {
    el("camera-info").textContent = `frame not decoded: ${e.message ?? e}`;
  } finally {
    camera.busy = false;
    const next = camera.pending;
    camera.pending = null;
    if (next) decodeFrame(next);
  }
}

// --- the connection --------------------------------------------------------------------

let client = null;
let retryMs = 500;

function connect() {
  const token = sessionStorage.getItem("tipcast-token") ?? "";
  const url = new URL("/", window.location.href);
  url.protocol = url.protocol === "https:" ? "wss:" : "ws:";
  if (token) url.searchParams.set("token", token);
  setConnection("connecting");
  state.canWrite = false;
  state.channels.clear();
  camera.sub = null;
  const ws = new WebSocket(url.toString(), [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const c = new FoxgloveClient({ ws });
  client = c;
  c.on("open", () => {
    setConnection("connected");
    retryMs = 500;
  });
  c.on("serverInfo", (info) => {
    el("pipeline").textContent = info.metadata?.pipeline ?? "";
    // A new run starts from empty buckets; a reconnect to the same run keeps them (the
    // history refills what was missed, merging is idempotent).
    if (state.sessionId !== undefined && state.sessionId !== info.sessionId) {
      for (const s of Object.values(S)) s.reset(s.w);
      state.metrics = {};
      state.simTime = 0;
    }
    state.sessionId = info.sessionId;
    c.getParameters([], "initial");
    c.subscribeParameterUpdates([]);
  });
  c.on("advertise", (channels) => {
    // The plotted series come from the history (startSeries), the rest by subscription.
    const series = [];
    for (const ch of channels) {
      const role = roleOf(ch, channels);
      if (!role) continue;
      if (role === "image") {
        camera.channels.push(ch);
        continue;
      }
      const entry = { ...ch, role, node: ch.topic.split("/")[1] };
      if (FEEDS[role]) series.push(entry);
      else state.channels.set(c.subscribe(ch.id), entry);
      if (role === "accel") {
        el("plot-accel-box").hidden = false;
        el("accel-unit").textContent = ch.topic === "/accel/accel" ? `m/s² (${ch.topic})` : `V (${ch.topic}, raw)`;
        panels.accel.plot.axes[1].label = ch.topic === "/accel/accel" ? "m/s²" : "V";
      }
    }
    el("plot-velocity-box").hidden = !channels.some((ch) => roleOf(ch, channels) === "truth");
    // The LED column of each image channel: a `column` output of the node reading it.
    for (const ch of channels) {
      if (!ch.topic.endsWith("/column")) continue;
      const node = state.graph?.nodes.find((n) => `/${n.name}` === ch.topic.slice(0, -"/column".length));
      const input = node?.inputs?.find((i) => camera.channels.some((img) => img.topic === i.topic));
      const imageTopic = input?.topic ?? (ch.topic === "/camera/column" ? "/rig/camera" : null);
      if (imageTopic) camera.columnChannel.set(imageTopic, ch);
    }
    if (camera.channels.length) {
      const select = el("camera-select");
      const current = select.value;
      select.replaceChildren(...camera.channels.map((ch) => new Option(ch.topic, ch.topic)));
      const preferred = camera.channels.find((ch) => ch.topic === current) ?? camera.channels.find((ch) => ch.topic.endsWith("/camera")) ?? camera.channels[0];
      select.value = preferred.topic;
      el("camera-box").hidden = false;
      updateCameraSubscription();
    }
    startSeries(c, series);
  });
  c.on("unadvertise", (ids) => {
    camera.channels = camera.channels.filter((ch) => !ids.includes(ch.id));
  });
  c.on("message", ({ subscriptionId, data }) => {
    const ch = state.channels.get(subscriptionId);
    if (!ch) return;
    handleMessage(ch, JSON.parse(decoder.decode(data)));
  });
  c.on("parameterValues", ({ parameters, id }) => {
    for (const p of parameters) state.parameters.set(p.name, p.value);
    drawParameters();
    if (id && id.startsWith("set:")) onStatus(0, `set ${parameters.map((p) => `${p.name} = ${p.value}`).join(", ")}`);
  });
  c.on("status", ({ level, message }) => {
    if (message.startsWith("token not accepted")) state.canWrite = false;
    onStatus(level, message);
  });
  c.on("close", () => {
    if (client !== c) return;
    camera.channels = [];
    setConnection("disconnected");
    setTimeout(connect, retryMs);
    retryMs = Math.min(5000, retryMs * 2);
  });
  c.on("error", () => {});
  state.canWrite = token !== "";
  el("write-state").textContent = token ? "token given" : "read-only";
}

function setParameter(name, value, type) {
  if (!client) return;
  const p = { name, value };
  if (type) p.type = type;
  client.setParameters([p], `set:${name}`);
}

// --- controls --------------------------------------------------------------------------

let paramInfo = new Map(); // from /api/graph: "/node/param" -> schema

function drawParameters() {
  const type = state.parameters.get("/fusion/type");
  el("fusion-control").hidden = type === undefined;
  if (type !== undefined && document.activeElement !== el("type-select")) el("type-select").value = String(type);
  const horizon = state.parameters.get("/predictor/horizon");
  el("horizon-control").hidden = horizon === undefined;
  if (horizon !== undefined && document.activeElement !== el("horizon-input")) el("horizon-input").value = horizon;
  const body = el("params").tBodies[0];
  for (const [name, info] of paramInfo) {
    if (!info.runtime) continue;
    let row = body.querySelector(`tr[data-name="${CSS.escape(name)}"]`);
    if (!row) {
      row = body.insertRow();
      row.dataset.name = name;
      row.insertCell().textContent = name;
      const input = document.createElement("input");
      input.className = "param-input";
      row.insertCell().append(input);
      const button = document.createElement("button");
      button.textContent = "set";
      button.addEventListener("click", () => {
        const text = input.value.trim();
        let value = text;
        if (info.type === "double" || info.type === "int") value = Number(text);
        if (info.type === "bool") value = text === "true";
        setParameter(name, value, info.type === "double" ? "float64" : undefined);
      });
      row.insertCell().append(button);
    }
    const input = row.querySelector("input");
    if (document.activeElement !== input && state.parameters.has(name)) input.value = String(state.parameters.get(name));
  }
}

el("type-select").addEventListener("change", (e) => {
  if (!state.canWrite) {
    const token = window.prompt("Token needed to switch the fusion type");
    if (!token) return;
    sessionStorage.setItem("tipcast-token", token);
    el("token").value = token;
    pendingType = Number(e.target.value);
    client?.close();
    return;
  }
  setParameter("/fusion/type", Number(e.target.value));
});
let pendingType = null;
el("horizon-apply").addEventListener("click", () => setParameter("/predictor/horizon", Number(el("horizon-input").value), "float64"));
el("token-form").addEventListener("submit", (e) => {
  e.preventDefault();
  sessionStorage.setItem("tipcast-token", el("token").value);
  client?.close();
});

// --- the node table and the strip's server counters ------------------------------------

async function pollGraph() {
  try {
    const g = await (await fetch("/api/graph", { cache: "no-store" })).json();
    state.graph = g;
    paramInfo = new Map(g.nodes.flatMap((n) => n.params.map((p) => [p.path, p])));
    const body = el("nodes").tBodies[0];
    body.replaceChildren();
    let slowest = null;
    for (const n of g.nodes) {
      const c = n.counters;
      if (!slowest || c.mean_ns > slowest.counters.mean_ns) slowest = n;
      const row = body.insertRow();
      for (const text of [n.name, n.kind, c.in, c.out, c.dropped, c.errors, (c.mean_ns / 1e3).toFixed(1), (c.p99_ns / 1e3).toFixed(1)]) {
        row.insertCell().textContent = String(text);
      }
    }
    el("lateness").textContent = g.lateness.n
      ? `lateness mean ${(g.lateness.mean_s * 1e3).toFixed(2)} ms, max ${(g.lateness.max_s * 1e3).toFixed(1)} ms`
      : "";
    el("slowest").textContent = slowest
      ? `slowest node ${slowest.name}: ${(slowest.counters.mean_ns / 1e3).toFixed(1)} µs mean, ${(slowest.counters.p99_ns / 1e3).toFixed(1)} µs p99`
      : "";
    const sv = g.server ?? {};
    el("server-drops").textContent =
      `server: handover drops ${sv.handover_drops ?? 0}, all clients' drops ${sv.client_drops ?? 0}` +
      (sv.history_requests !== undefined ? `, history requests ${sv.history_requests}` : "");
    el("server-drops").className = sv.handover_drops ? "bad" : "";
    drawParameters();
  } catch {
    // the server is gone or restarting; the WebSocket reconnects
  }
}
setInterval(pollGraph, 1000);
pollGraph();

// A fusion type chosen before the token was given is sent once the new connection can write.
setInterval(() => {
  if (pendingType !== null && state.connection === "connected" && state.canWrite && state.sessionId) {
    setParameter("/fusion/type", pendingType);
    pendingType = null;
  }
}, 200);

el("token").value = sessionStorage.getItem("tipcast-token") ?? "";
connect();
