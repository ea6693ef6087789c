// tipcast's live dashboard: a Foxglove WebSocket client (@foxglove/ws-protocol) drawing
// uPlot charts of the rig's truth, the fusion's estimate, the prediction at its target
// time and the platform velocity, with the eval nodes' running error, the node table
// (GET /api/graph) and controls for runtime parameters.
//
// Every message is kept (ring buffers of the last WINDOW_S seconds) and the charts are
// decimated when drawn: each pixel column shows the mean of the samples that fall in it,
// so an 11 kHz topic costs a bucket sum per sample and a fixed number of points per frame.
import "uplot/dist/uPlot.min.css";
import "./style.css";
import uPlot from "uplot";
import { FoxgloveClient } from "@foxglove/ws-protocol";

const WINDOW_S = 10;
const BUCKETS = 800;
const REDRAW_MS = 100;

/// Time series in a growable ring buffer of (t, value) pairs, trimmed to the window.
class Series {
  constructor() {
    this.t = new Float64Array(1024);
    this.v = new Float64Array(1024);
    this.start = 0;
    this.n = 0;
    this.total = 0;
  }
  push(t, v) {
    if (this.n === this.t.length) this.#grow();
    const i = (this.start + this.n) % this.t.length;
    this.t[i] = t;
    this.v[i] = v;
    this.n++;
    this.total++;
  }
  trim(before) {
    while (this.n > 0 && this.t[this.start] < before) {
      this.start = (this.start + 1) % this.t.length;
      this.n--;
    }
  }
  last() {
    return this.n ? this.t[(this.start + this.n - 1) % this.t.length] : -Infinity;
  }
  /// Mean per bucket over [t0, t1); null where a bucket has no sample.
  buckets(t0, t1, count) {
    const sum = new Float64Array(count), num = new Uint32Array(count);
    const width = (t1 - t0) / count;
    for (let k = 0; k < this.n; k++) {
      const i = (this.start + k) % this.t.length;
      const b = Math.floor((this.t[i] - t0) / width);
      if (b < 0 || b >= count) continue;
      sum[b] += this.v[i];
      num[b]++;
    }
    const out = new Array(count);
    for (let b = 0; b < count; b++) out[b] = num[b] ? sum[b] / num[b] : null;
    return out;
  }
  #grow() {
    const cap = this.t.length * 2;
    const t = new Float64Array(cap), v = new Float64Array(cap);
    for (let k = 0; k < this.n; k++) {
      const i = (this.start + k) % this.t.length;
      t[k] = this.t[i];
      v[k] = this.v[i];
    }
    this.t = t;
    this.v = v;
    this.start = 0;
  }
}

/// What the page shows, exposed for the browser test as window.tipcast.
const state = {
  connection: "connecting",
  canWrite: false,
  channels: new Map(), // channel id -> channel
  parameters: new Map(), // "/node/param" -> value
  series: {},
  received: 0,
  statuses: [],
  metrics: {},
  simTime: 0,
};
window.tipcast = state;

const el = (id) => document.getElementById(id);
const decoder = new TextDecoder();

function log(text, level = 0) {
  state.statuses.push({ level, text });
  const li = document.createElement("li");
  li.className = `level-${level}`;
  li.textContent = text;
  const ul = el("log");
  ul.prepend(li);
  while (ul.children.length > 6) ul.lastChild.remove();
}

function setConnection(s) {
  state.connection = s;
  const e = el("conn-state");
  e.textContent = s;
  e.className = `state state-${s}`;
}

// --- the charts ------------------------------------------------------------------------

function makePlot(target, labels, colors) {
  const width = () => Math.max(300, target.parentElement.clientWidth - 10);
  const series = [{ label: "t (s)" }];
  labels.forEach((label, i) => series.push({ label, stroke: colors[i], width: 1.5, spanGaps: true }));
  const plot = new uPlot(
    { width: width(), height: 220, series, scales: { x: { time: false } }, axes: [{ label: "t (s)" }, {}] },
    [[], ...labels.map(() => [])],
    target,
  );
  window.addEventListener("resize", () => plot.setSize({ width: width(), height: 220 }));
  return plot;
}

const plots = {
  deflection: {
    plot: makePlot(el("plot-deflection"), ["truth", "estimate", "prediction"], ["#222", "#1f77b4", "#d62728"]),
    series: ["truth", "estimate", "prediction"],
    scale: 1000,
  },
  velocity: { plot: makePlot(el("plot-velocity"), ["velocity"], ["#2ca02c"]), series: ["velocity"], scale: 1 },
  accel: { plot: makePlot(el("plot-accel"), ["accel x"], ["#9467bd"]), series: ["accel"], scale: 1 },
};
for (const name of ["truth", "estimate", "prediction", "velocity", "accel"]) state.series[name] = new Series();

function redraw() {
  let tEnd = -Infinity;
  for (const s of Object.values(state.series)) tEnd = Math.max(tEnd, s.last());
  if (!isFinite(tEnd)) return;
  const t1 = tEnd, t0 = t1 - WINDOW_S;
  for (const s of Object.values(state.series)) s.trim(t0 - 1);
  const xs = new Array(BUCKETS);
  for (let b = 0; b < BUCKETS; b++) xs[b] = t0 + ((b + 0.5) * (t1 - t0)) / BUCKETS;
  for (const p of Object.values(plots)) {
    const ys = p.series.map((name) => state.series[name].buckets(t0, t1, BUCKETS).map((v) => (v === null ? null : v * p.scale)));
    p.plot.setData([xs, ...ys]);
  }
  el("sim-time").textContent = `t = ${state.simTime.toFixed(2)} s`;
}
setInterval(redraw, REDRAW_MS);

// --- choosing what to plot from the advertised channels ---------------------------------

/// Maps a channel to the series it feeds, by message type and the contract's node names
/// (rig, fusion, predictor, eval), so the page works for the main pipeline and for others.
function roleOf(ch) {
  const type = ch.schemaName.replace(/^tipcast\./, "");
  const node = ch.topic.split("/")[1] ?? "";
  if (type === "truth") return "truth";
  if (type === "estimate" && node.startsWith("fusion")) return "estimate";
  if (type === "prediction" && node.startsWith("predictor")) return "prediction";
  if (type === "vector3" && ch.topic.endsWith("/accel") && node === "rig") return "accel";
  if (type === "scalar" && ch.topic.endsWith("/error") && node.startsWith("eval")) return "error";
  if (type === "scalar" && node === "rig" && ch.topic === "/rig/out") return "truth-scalar";
  if (type === "scalar" && node === "fusion") return "estimate-scalar";
  if (type === "scalar" && node === "predictor") return "prediction-scalar";
  return null;
}

function handleMessage(ch, msg) {
  state.received++;
  if (typeof msg.t === "number") state.simTime = Math.max(state.simTime, msg.t);
  switch (ch.role) {
    case "truth":
      state.series.truth.push(msg.t, msg.tip_w);
      state.series.velocity.push(msg.t, msg.base_v);
      break;
    case "truth-scalar":
      if (!state.hasTruth) state.series.truth.push(msg.t, msg.value);
      break;
    case "estimate":
    case "estimate-scalar":
      state.series.estimate.push(msg.t, msg.value);
      break;
    case "prediction":
      state.series.prediction.push(msg.t_target, msg.value);
      break;
    case "prediction-scalar":
      state.series.prediction.push(msg.t, msg.value);
      break;
    case "accel":
      state.series.accel.push(msg.t, msg.x);
      break;
    case "error": {
      const m = (state.metrics[ch.node] ??= { sum2: 0, max: 0, n: 0 });
      m.sum2 += msg.value * msg.value;
      m.max = Math.max(m.max, Math.abs(msg.value));
      m.n++;
      break;
    }
  }
}

function drawMetrics() {
  const body = el("metrics").tBodies[0];
  body.replaceChildren();
  for (const [name, m] of Object.entries(state.metrics)) {
    const row = body.insertRow();
    const rmse = Math.sqrt(m.sum2 / Math.max(1, m.n));
    for (const text of [name, (rmse * 1e3).toFixed(3), (m.max * 1e3).toFixed(3), String(m.n)]) {
      row.insertCell().textContent = text;
    }
  }
}
setInterval(drawMetrics, 500);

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
  const ws = new WebSocket(url.toString(), [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const c = new FoxgloveClient({ ws });
  client = c;
  c.on("open", () => {
    setConnection("connected");
    retryMs = 500;
  });
  c.on("serverInfo", (info) => {
    el("pipeline").textContent = info.metadata?.pipeline ?? "";
    state.sessionId = info.sessionId;
    c.getParameters([], "initial");
    c.subscribeParameterUpdates([]);
  });
  c.on("advertise", (channels) => {
    state.hasTruth = channels.some((ch) => roleOf(ch) === "truth");
    for (const ch of channels) {
      const role = roleOf(ch);
      if (!role) continue;
      if (role === "truth-scalar" && state.hasTruth) continue;
      const sub = c.subscribe(ch.id);
      state.channels.set(sub, { ...ch, role, node: ch.topic.split("/")[1] });
      if (role === "accel") el("plot-accel-box").hidden = false;
    }
  });
  c.on("message", ({ subscriptionId, data }) => {
    const ch = state.channels.get(subscriptionId);
    if (!ch) return;
    handleMessage(ch, JSON.parse(decoder.decode(data)));
  });
  c.on("parameterValues", ({ parameters, id }) => {
    for (const p of parameters) state.parameters.set(p.name, p.value);
    drawParameters();
    if (id && id.startsWith("set:")) log(`set ${parameters.map((p) => `${p.name} = ${p.value}`).join(", ")}`);
  });
  c.on("status", ({ level, message }) => {
    if (message.startsWith("token not accepted")) state.canWrite = false;
    log(message, level);
  });
  c.on("close", () => {
    if (client !== c) return;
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

// --- the node table --------------------------------------------------------------------

async function pollGraph() {
  try {
    const g = await (await fetch("/api/graph", { cache: "no-store" })).json();
    state.graph = g;
    paramInfo = new Map(g.nodes.flatMap((n) => n.params.map((p) => [p.path, p])));
    const body = el("nodes").tBodies[0];
    body.replaceChildren();
    for (const n of g.nodes) {
      const c = n.counters;
      const row = body.insertRow();
      for (const text of [n.name, n.kind, c.in, c.out, c.dropped, c.errors, (c.mean_ns / 1e3).toFixed(1), (c.p99_ns / 1e3).toFixed(1)]) {
        row.insertCell().textContent = String(text);
      }
    }
    el("lateness").textContent = g.lateness.n ? `lateness mean ${(g.lateness.mean_s * 1e3).toFixed(2)} ms, max ${(g.lateness.max_s * 1e3).toFixed(2)} ms` : "";
    if (!g.running) el("sim-time").textContent += " (run ended)";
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
