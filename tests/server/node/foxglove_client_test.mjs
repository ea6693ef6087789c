// Node.js test of the monitoring server with the official @foxglove/ws-protocol client over
// the `ws` package, against `tipcast run PIPELINE --fast`:
//   - a prediction topic (/predictor/...) streams messages that decode to JSON;
//   - a client without the token is refused a write with a level-2 status;
//   - with the token, a runtime parameter of the fusion (/fusion/type 4 -> 3 when the EKF
//     fusion is there, else its first runtime number parameter) changes: the reply
//     parameterValues, the push to parameter subscribers and the runtime/events stream show it.
// Usage: node foxglove_client_test.mjs TIPCAST_BINARY PIPELINE.yaml
// The npm packages are those of server/web (TIPCAST_WEB_DIR), installed by install-deps.sh.
import { fail, startTipcast, waitFor, webRequire } from "./common.mjs";

const { FoxgloveClient } = webRequire("@foxglove/ws-protocol");
const WebSocket = webRequire("ws");

const [binary, pipeline] = process.argv.slice(2);
if (!binary || !pipeline) fail("usage: foxglove_client_test.mjs TIPCAST_BINARY PIPELINE");
const TOKEN = "node-test-token";
const decoder = new TextDecoder();

function open(address, token) {
  const url = `ws://${address}/${token ? `?token=${encodeURIComponent(token)}` : ""}`;
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const seen = { channels: [], statuses: [], params: [], messages: new Map(), info: null, closed: false };
  client.on("serverInfo", (i) => (seen.info = i));
  client.on("advertise", (c) => seen.channels.push(...c));
  client.on("status", (s) => seen.statuses.push(s));
  client.on("parameterValues", (p) => seen.params.push(p));
  client.on("close", () => (seen.closed = true));
  client.on("error", () => {});
  client.on("message", ({ subscriptionId, data }) => {
    const list = seen.messages.get(subscriptionId) ?? [];
    list.push(JSON.parse(decoder.decode(data)));
    seen.messages.set(subscriptionId, list);
  });
  return { client, seen };
}

const tipcast = await startTipcast(binary, ["run", pipeline, "--fast", "--duration", "100000", "--token", TOKEN]);
const timer = setTimeout(() => {
  tipcast.proc.kill("SIGKILL");
  fail("test took longer than 20 s");
}, 20000);

try {
  const graph = await (await fetch(`http://${tipcast.address}/api/graph`)).json();

  // 1. The prediction topic streams and decodes.
  const reader = open(tipcast.address);
  await waitFor("serverInfo and advertise", () => reader.seen.info && reader.seen.channels.length > 0);
  if (!reader.seen.info.capabilities.includes("parameters")) fail("no parameters capability");
  const prediction = reader.seen.channels.find((c) => c.topic.startsWith("/predictor/"));
  if (!prediction) fail(`no /predictor/ channel in ${reader.seen.channels.map((c) => c.topic)}`);
  if (prediction.encoding !== "json") fail(`encoding ${prediction.encoding}`);
  const schema = JSON.parse(prediction.schema);
  const predSub = reader.client.subscribe(prediction.id);
  await waitFor(`20 messages on ${prediction.topic}`, () => (reader.seen.messages.get(predSub) ?? []).length >= 20);
  for (const m of reader.seen.messages.get(predSub).slice(0, 20)) {
    for (const key of schema.required) {
      if (!(key in m)) fail(`message ${JSON.stringify(m)} lacks '${key}' of its schema`);
    }
    if (typeof m.value !== "number" || !Number.isFinite(m.value)) fail(`bad value in ${JSON.stringify(m)}`);
  }
  console.log(`ok: ${prediction.topic} streams (${reader.seen.messages.get(predSub).length} messages)`);

  // Which parameter to switch: /fusion/type 4 -> 3, or the fusion's first runtime number.
  const fusion = graph.nodes.find((n) => n.name === "fusion");
  if (!fusion) fail("no fusion node in /api/graph");
  const typeParam = fusion.params.find((p) => p.name === "type" && p.runtime);
  const param = typeParam ?? fusion.params.find((p) => p.runtime && (p.type === "double" || p.type === "int"));
  if (!param) fail("the fusion node has no runtime-settable number parameter");
  const from = param.value;
  const to = typeParam ? 3 : from * 2 + 1;
  if (typeParam && from !== 4) fail(`/fusion/type starts at ${from}, not 4`);

  // 2. Without the token a write is refused with a level-2 status and changes nothing.
  reader.client.setParameters([{ name: param.path, value: to }], "ro");
  await waitFor("level-2 status for the read-only write", () => reader.seen.statuses.some((s) => s.level === 2));
  const roReply = await waitFor("the read-only reply", () => reader.seen.params.find((p) => p.id === "ro"));
  if (roReply.parameters[0].value !== from) fail(`read-only write changed ${param.path} to ${roReply.parameters[0].value}`);
  console.log(`ok: write without the token refused: ${reader.seen.statuses.find((s) => s.level === 2).message}`);

  // 3. With the token the change lands, is replied, pushed, and announced on runtime/events.
  const events = reader.seen.channels.find((c) => c.topic === "/runtime/events");
  const evSub = reader.client.subscribe(events.id);
  reader.client.subscribeParameterUpdates([param.path]);
  reader.client.getParameters([param.path], "sync");
  await waitFor("the sync reply", () => reader.seen.params.find((p) => p.id === "sync"));
  const writer = open(tipcast.address, TOKEN);
  await waitFor("the writer's serverInfo", () => writer.seen.info);
  const setArgs = { name: param.path, value: to };
  if (param.type === "double") setArgs.type = "float64";
  writer.client.setParameters([setArgs], "set");
  const reply = await waitFor("the setParameters reply", () => writer.seen.params.find((p) => p.id === "set"));
  if (reply.parameters[0]?.value !== to) fail(`reply ${JSON.stringify(reply)}`);
  if (writer.seen.statuses.some((s) => s.level === 2)) fail(`write refused: ${JSON.stringify(writer.seen.statuses)}`);
  // Read-your-writes: right after the reply, another client reads the new value back (it
  // used to read the old one in about 1 run of 3, before the node had applied it).
  reader.client.getParameters([param.path], "after-set");
  const readBack = await waitFor("getParameters right after the set", () => reader.seen.params.find((p) => p.id === "after-set"));
  if (readBack.parameters[0]?.value !== to) fail(`read back ${JSON.stringify(readBack)} right after setting ${to}`);
  await waitFor("the parameter push", () =>
    reader.seen.params.some((p) => !p.id && p.parameters.some((e) => e.name === param.path && e.value === to)),
  );
  const expected = `param fusion.${param.name} = ${to}`;
  await waitFor(`'${expected}' on /runtime/events`, () =>
    (reader.seen.messages.get(evSub) ?? []).some((m) => m.text.startsWith(expected)),
  );
  const after = await (await fetch(`http://${tipcast.address}/api/graph`)).json();
  const now = after.nodes.find((n) => n.name === "fusion").params.find((p) => p.name === param.name).value;
  if (now !== to) fail(`/api/graph shows ${param.path} = ${now}`);
  console.log(`ok: ${param.path} ${from} -> ${to} replied, pushed, on /runtime/events and in /api/graph`);

  reader.client.close();
  writer.client.close();
  const exit = await tipcast.stop();
  if (exit.code !== 1) fail(`tipcast, stopped by SIGTERM, ended with ${JSON.stringify(exit)}, not exit 1`);
  clearTimeout(timer);
  console.log("PASS");
} catch (e) {
  await tipcast.stop();
  fail(`${e.message}\n--- tipcast stderr ---\n${tipcast.stderr().slice(-3000)}`);
}
