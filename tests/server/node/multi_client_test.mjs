// Node.js test of the monitoring server with several official @foxglove/ws-protocol clients
// at once over the `ws` package, against 10 s of `tipcast run PIPELINE --realtime` (issue 17):
//   - 2 clients subscribed to every channel and 2 to /predictor/prediction and
//     /fusion/estimate ("reading" clients): on every subscription each message's per-topic
//     `seq` is the previous one + 1 (image channels, rate-limited by design: only increasing),
//     every steady topic still flows in the second half of the window, and none of them is
//     told it is too slow;
//   - 1 client subscribed to every channel stops reading for 4 s (its TCP socket paused): the
//     server drops its oldest messages, counts them (/api/graph server.client_drops > 0), tells
//     it so (level-1 "client too slow: dropped N ..." statuses once it reads again, N in all at
//     least the seq gaps it sees) and keeps it connected;
//   - the counters agree with the clients: server.client_drops is the sum of the drops the
//     clients were told of, server.handover_drops is 0, and once every client has unsubscribed
//     and the server has written what it had queued, server.messages_sent is the sum of the
//     messages the clients received.
// A gap is a gap: no allowance for a loaded machine. So that the test's own clients are not the
// slow readers on a loaded 2-core machine, each client runs on its own worker thread (as real
// clients are separate processes) and does little per message beyond what the official
// client does (about 2 us): `seq` is read from the bytes and `t` from the frame's timestamp;
// every 1000th message of a subscription is also JSON-parsed and checked against them.
// Two clients on every channel, not more: the official client costs 2-3 us a message, and
// 2 x 72,000 messages a second already take most of a core next to tipcast's (ctest runs the
// test alone, RUN_SERIAL, for that reason).
// Usage: node multi_client_test.mjs TIPCAST_BINARY PIPELINE.yaml
// The npm packages are those of server/web (TIPCAST_WEB_DIR), installed by install-deps.sh.
import { readFileSync } from "node:fs";
import { loadavg } from "node:os";
import { isMainThread, parentPort, Worker, workerData } from "node:worker_threads";
import { fail, startTipcast, waitFor, webRequire } from "./common.mjs";

const PAIR_TOPICS = ["/predictor/prediction", "/fusion/estimate"];

if (isMainThread) await main();
else runClient(workerData);

// ---- One client, on its worker thread: answers the main thread's commands {id, cmd}. ----

/// The number after `key` in the JSON bytes `buf` (up to the next ',' or '}'), or NaN.
function numberAfter(buf, key) {
  const at = buf.indexOf(key);
  if (at < 0) return NaN;
  let end = at + key.length;
  while (end < buf.length && buf[end] !== 0x2c /* , */ && buf[end] !== 0x7d /* } */) ++end;
  return Number(buf.toString("latin1", at + key.length, end));
}

function runClient({ address, name, all, imageTopics }) {
  const { FoxgloveClient } = webRequire("@foxglove/ws-protocol");
  const WebSocket = webRequire("ws");
  const SEQ_KEY = Buffer.from('"seq":');
  const decoder = new TextDecoder();
  const ws = new WebSocket(`ws://${address}/`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const c = { info: null, channels: [], statuses: [], subs: new Map(), closed: false, unknown: 0, bad: [], received: 0, told: 0 };
  client.on("serverInfo", (i) => (c.info = i));
  client.on("advertise", (chs) => c.channels.push(...chs));
  client.on("status", (s) => {
    c.statuses.push({ level: s.level, message: s.message });
    c.told += Number(s.message.match(/client too slow: dropped (\d+)/)?.[1] ?? 0);
  });
  client.on("close", () => (c.closed = true));
  client.on("error", () => {});
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const s = c.subs.get(subscriptionId);
    if (!s) {
      ++c.unknown;
      return;
    }
    const buf = Buffer.from(data.buffer, data.byteOffset, data.byteLength);
    const seq = numberAfter(buf, SEQ_KEY);
    const t = Number(timestamp) / 1e9;  // the frame's timestamp is the message's t, in ns
    if (s.n % 1000 === 0) {
      const m = JSON.parse(decoder.decode(data));
      if (m.seq !== seq || Math.abs(m.t - t) > 1e-9) c.bad.push(`${s.topic}: read seq ${seq} t ${t} from ${JSON.stringify(m).slice(0, 200)}`);
    }
    if (!Number.isInteger(seq)) return c.bad.push(`${s.topic}: no integer seq in ${buf.toString("utf8", 0, 200)}`);
    ++s.n;
    ++c.received;
    if (s.last !== null) {
      const d = seq - s.last;
      if (d <= 0) s.disorder.push(`${s.last} -> ${seq}`);
      else if (d > 1) {
        ++s.gaps;
        s.missing += d - 1;
        s.largest = Math.max(s.largest, d - 1);
        if (s.where.length < 3) s.where.push(`${s.last} -> ${seq}`);
      }
    }
    s.last = seq;
    s.lastT = t;
  });

  const commands = {
    ready: () => (c.info && c.channels.length > 0 ? { channels: c.channels.map((ch) => ({ topic: ch.topic, schemaName: ch.schemaName })) } : null),
    subscribe: () => {
      for (const ch of c.channels) {
        if (!all && !PAIR_TOPICS.includes(ch.topic)) continue;
        const image = imageTopics.includes(ch.topic);
        c.subs.set(client.subscribe(ch.id), { topic: ch.topic, image, n: 0, last: null, lastT: NaN, gaps: 0, missing: 0, largest: 0, where: [], disorder: [] });
      }
      return { subscriptions: c.subs.size };
    },
    pause: () => (ws._socket.pause(), { received: c.received }),
    resume: () => (ws._socket.resume(), { received: c.received }),
    unsubscribe: () => {
      for (const id of c.subs.keys()) client.unsubscribe(id);
      return {};
    },
    count: () => ({ received: c.received, told: c.told }),
    report: () => ({ ...c, info: undefined, channels: undefined, subs: [...c.subs.values()] }),
    close: () => (client.close(), {}),
  };
  parentPort.on("message", ({ id, cmd }) => parentPort.postMessage({ id, result: commands[cmd]() }));
}

// ---- The main thread: starts tipcast and the clients, runs the window, checks. ----

async function main() {
  const WINDOW_MS = 10000;  // subscribed this long
  const PAUSE_AT_MS = 2000, RESUME_AT_MS = 6000;  // the slow client does not read in between
  const [binary, pipeline] = process.argv.slice(2);
  if (!binary || !pipeline) fail("usage: multi_client_test.mjs TIPCAST_BINARY PIPELINE");
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const tipcast = await startTipcast(binary, ["run", pipeline, "--realtime", "--duration", "40"]);
  const graphOf = async () => (await fetch(`http://${tipcast.address}/api/graph`)).json();
  const workers = [];
  const timer = setTimeout(() => {
    tipcast.proc.kill("SIGKILL");
    fail("test took longer than 40 s");
  }, 40000);

  try {
    const graph = await graphOf();
    const imageTopics = graph.topics.filter((t) => t.type === "image").map((t) => t.name);
    const eventTopics = new Set(graph.topics.filter((t) => t.type === "event").map((t) => t.name));
    let nextCall = 0;
    const pending = new Map();
    const start = (name, all) => {
      const w = new Worker(new URL(import.meta.url), { workerData: { address: tipcast.address, name, all, imageTopics } });
      w.on("message", ({ id, result }) => pending.get(id)(result));
      w.on("error", (e) => pending.forEach((resolve) => resolve({ error: `${name}: ${e.stack}` })));
      const client = { name, all, worker: w };
      client.call = (cmd) =>
        new Promise((resolve) => {
          const id = nextCall++;
          pending.set(id, (r) => {
            pending.delete(id);
            resolve(r);
          });
          w.postMessage({ id, cmd });
        }).then((r) => {
          if (r?.error) throw new Error(r.error);
          return r;
        });
      workers.push(w);
      return client;
    };
    const reading = [...[0, 1].map((i) => start(`all-${i}`, true)), ...[0, 1].map((i) => start(`pair-${i}`, false))];
    const slow = start("slow", true);
    const clients = [...reading, slow];
    const each = (cmd) => Promise.all(clients.map((c) => c.call(cmd)));
    const readies = await waitFor("every client's serverInfo and advertise", async () => {
      const r = await each("ready");
      return r.every(Boolean) && r;
    });
    for (const ch of readies[0].channels) {
      if (imageTopics.includes(ch.topic)) console.log(`image channel ${ch.topic}: schemaName ${ch.schemaName}`);
    }
    for (const topic of PAIR_TOPICS) {
      if (!readies[0].channels.some((ch) => ch.topic === topic)) fail(`no ${topic} channel`);
    }

    await each("subscribe");
    const t0 = Date.now();
    await sleep(PAUSE_AT_MS);
    const pausedAt = (await slow.call("pause")).received;
    await sleep(RESUME_AT_MS - PAUSE_AT_MS);
    const readWhilePaused = (await slow.call("resume")).received - pausedAt;
    await sleep(Math.max(0, WINDOW_MS - (Date.now() - t0)));

    // End of the window: where the run is, then every client unsubscribes; the server writes
    // what it had queued and no more, so messages_sent settles at what the clients received,
    // and reports the last drops within a second, so client_drops settles at what they were told.
    const nowS = (await graphOf()).now_s;
    await each("unsubscribe");
    let server = null, received = 0;
    await waitFor(
      "server.messages_sent and client_drops to equal what the clients received and were told",
      async () => {
        server = (await graphOf()).server;
        const counts = await each("count");
        received = counts.reduce((sum, r) => sum + r.received, 0);
        return server.messages_sent === received && server.client_drops === counts.reduce((sum, r) => sum + r.told, 0);
      },
      5000,
      200,
    ).catch(() => {});

    const errors = [], details = [];  // details: per topic, listed after the rest
    const tooSlow = (r) => r.statuses.filter((s) => /client too slow/.test(s.message));
    for (const c of clients) {
      const r = await c.call("report");
      let gaps = 0, largest = 0, missing = 0, imageGaps = 0, images = 0;
      for (const s of r.subs) {
        if (s.disorder.length) details.push(`${c.name} ${s.topic}: seq not increasing: ${s.disorder.slice(0, 3).join(", ")}`);
        if (s.image) {
          images += s.n;
          imageGaps += s.missing;
          continue;
        }
        gaps += s.gaps;
        missing += s.missing;
        largest = Math.max(largest, s.largest);
      }
      const drops = tooSlow(r).reduce((sum, s) => sum + Number(s.message.match(/dropped (\d+)/)?.[1] ?? NaN), 0);
      console.log(
        `client ${c.name}: ${r.subs.length} subscriptions, received ${r.received}, gaps ${gaps} (${missing} messages missing), ` +
          `largest gap ${largest}, image frames ${images} (seq skipped ${imageGaps}), drops reported ${drops} ` +
          `(${tooSlow(r).length} statuses)${r.closed ? ", DISCONNECTED" : ""}`,
      );
      Object.assign(c, { report: r, missing, drops });
      if (r.closed) errors.push(`${c.name}: disconnected`);
      for (const b of r.bad.slice(0, 3)) errors.push(`${c.name} ${b}`);
      if (r.unknown) errors.push(`${c.name}: ${r.unknown} messages for subscriptions it does not have`);
      for (const s of r.statuses) if (!/client too slow/.test(s.message)) console.log(`  ${c.name} status level ${s.level}: ${s.message}`);
    }
    console.log(`server: ${JSON.stringify(server)}; now_s ${nowS.toFixed(2)} at the end of the window`);
    console.log(`slow client: received ${readWhilePaused} messages while paused`);
    // Who had the CPU: a loaded machine shows here, not as an allowance in the checks.
    const cpu = process.cpuUsage();
    const ticks = readFileSync(`/proc/${tipcast.proc.pid}/stat`, "utf8").split(") ")[1].split(" ");
    console.log(
      `CPU: the clients ${((cpu.user + cpu.system) / 1e6).toFixed(1)} s, tipcast ` +
        `${((Number(ticks[11]) + Number(ticks[12])) / 100).toFixed(1)} s, in ${process.uptime().toFixed(1)} s; ` +
        `load average ${loadavg().map((l) => l.toFixed(1)).join(" ")}`,
    );

    for (const c of reading) {
      for (const s of c.report.subs) {
        if (s.n === 0 && !eventTopics.has(s.topic)) details.push(`${c.name} ${s.topic}: no message in ${WINDOW_MS / 1000} s`);
        if (!s.image && s.gaps) {
          details.push(`${c.name} ${s.topic}: ${s.gaps} gaps, ${s.missing} messages missing, largest ${s.largest} (${s.where.join(", ")})`);
        }
        // A steady topic (over 2 messages a second) still flows in the window's second half.
        if (!s.image && s.n > 2 * (WINDOW_MS / 1000) && !(s.lastT >= nowS - WINDOW_MS / 2000)) {
          details.push(`${c.name} ${s.topic}: the last message is from t = ${s.lastT} s, the window ended at ${nowS.toFixed(2)} s`);
        }
      }
      if (tooSlow(c.report).length) errors.push(`${c.name}: told it is too slow: ${tooSlow(c.report)[0].message}`);
    }
    if (!(server.client_drops > 0)) errors.push(`server.client_drops ${server.client_drops}: the slow client was not dropped`);
    if (!tooSlow(slow.report).some((s) => s.level === 1)) errors.push("the slow client got no level-1 'client too slow' status");
    const told = clients.reduce((sum, c) => sum + c.drops, 0);
    if (told !== server.client_drops) errors.push(`the clients were told of ${told} drops, server.client_drops is ${server.client_drops}`);
    for (const c of clients) {
      if (c.missing > c.drops) errors.push(`${c.name} misses ${c.missing} messages and was told of ${c.drops} drops`);
    }
    if (server.handover_drops) {
      errors.push(`server.handover_drops ${server.handover_drops}: messages lost before any client (the server did not take them)`);
    }
    if (server.messages_sent !== received) {
      errors.push(`server.messages_sent ${server.messages_sent} != ${received} messages received by the clients`);
    }

    await each("close");
    const exit = await tipcast.stop();
    clearTimeout(timer);
    await Promise.all(workers.map((w) => w.terminate()));
    if (exit.code !== 1) errors.push(`tipcast, stopped by SIGTERM, ended with ${JSON.stringify(exit)}, not exit 1`);
    if (errors.length || details.length) {
      fail(`${errors.length + details.length} problems:\n  ${[...errors, ...details].slice(0, 60).join("\n  ")}`);
    }
    console.log("PASS");
  } catch (e) {
    await tipcast.stop();
    fail(`${e.stack}\n--- tipcast stderr ---\n${tipcast.stderr().slice(-3000)}`);
  }
}
