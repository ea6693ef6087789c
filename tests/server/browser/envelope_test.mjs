// Unit test of the dashboard's series store (server/web/src/envelope.mjs), in Node.js
// without a browser: deterministic samples, fixed time steps.
//   - columns() gives exactly the min and max of the samples in each column (brute force);
//   - a GET /api/history response merged into live buckets that overlap it (the bucket the
//     snapshot cut in two, and more) gives the same buckets as one store fed every sample,
//     and merging it a second time changes nothing (min/max merging is idempotent);
//   - answers polled every 0.1 s for the last 0.25 s, cut mid-bucket, merged one after
//     another give the same buckets and message count as all samples;
//   - a history on a coarser grid than the live buckets leaves no gap and loses no extreme;
//   - memory is fixed: 100 s at 11 kHz keeps the same bytes and at most the window;
//   - a prediction is drawn at its t_target; a message older than the ring is counted stale.
// Usage: node envelope_test.mjs
import { Envelope, WINDOW_S, SLACK_S } from "../../../server/web/src/envelope.mjs";

let failures = 0;
function check(ok, what) {
  if (!ok) {
    console.error(`FAIL: ${what}`);
    failures++;
  }
}

const RATE = 11000;
const signal = (t) => Math.sin(2 * Math.PI * 1.7 * t) + 0.3 * Math.sin(2 * Math.PI * 913 * t);
const samples = (t0, t1) => {
  const out = [];
  for (let j = Math.ceil(t0 * RATE); j < t1 * RATE; j++) out.push(j / RATE);
  return out;
};
const feed = (env, ts, f = signal) => {
  for (const t of ts) {
    const i = env.slot(t);
    if (i >= 0) env.put(0, i, f(t));
  }
};
/// Bins samples as the server's history does: bucket k = floor(t / w) starts at k * w.
function history(ts, w, name = "value", f = signal) {
  const byK = new Map();
  for (const t of ts) {
    const k = Math.floor(t / w), v = f(t);
    const b = byK.get(k) ?? { n: 0, min: Infinity, max: -Infinity };
    b.n++;
    b.min = Math.min(b.min, v);
    b.max = Math.max(b.max, v);
    byK.set(k, b);
  }
  const ks = [...byK.keys()].sort((a, b) => a - b);
  return {
    t: ks.map((k) => k * w),
    n: ks.map((k) => byK.get(k).n),
    min: { [name]: ks.map((k) => byK.get(k).min) },
    max: { [name]: ks.map((k) => byK.get(k).max) },
  };
}
const buckets = (env) => {
  const m = new Map();
  for (let i = 0; i < env.cap; i++) if (env.n[i]) m.set(env.key[i], [env.min[0][i], env.max[0][i]]);
  return m;
};

// columns() against brute force.
{
  const env = new Envelope(["value"]);
  const ts = samples(0, 3);
  feed(env, ts);
  const ncol = 97, t0 = 0.2, cw = 2.5 / ncol;
  const lo = new Array(ncol).fill(null), hi = new Array(ncol).fill(null);
  env.columns(0, t0, cw, 1000, lo, hi);
  // Each bucket goes whole into the column holding its middle.
  const want = Array.from({ length: ncol }, () => [Infinity, -Infinity]);
  for (const t of ts) {
    const c = Math.floor((Math.floor(t / env.w) * env.w + env.w / 2 - t0) / cw);
    if (c < 0 || c >= ncol) continue;
    want[c][0] = Math.min(want[c][0], signal(t) * 1000);
    want[c][1] = Math.max(want[c][1], signal(t) * 1000);
  }
  let bad = 0;
  for (let c = 0; c < ncol; c++) if (lo[c] !== want[c][0] || hi[c] !== want[c][1]) bad++;
  check(bad === 0, `columns(): ${bad} of ${ncol} columns differ from the samples' min/max`);
  check(lo.every((v) => v !== null), "columns(): a column without data in continuous samples");
}

// History merged into overlapping live buckets: the same as all samples in one store.
{
  const all = new Envelope(["value"]);
  feed(all, samples(0, 6));
  const page = new Envelope(["value"]);
  feed(page, samples(3.5345, 6)); // subscribed at 3.5345 s (mid-bucket)...
  const h = history(samples(0, 4.0055), 0.01); // ...the snapshot taken at 4.0055 s, mid-bucket too
  page.mergeHistory(h, 0.01, ["value"]);
  const a = buckets(all), b = buckets(page);
  let differ = 0;
  for (const [k, v] of a) if (!b.has(k) || b.get(k)[0] !== v[0] || b.get(k)[1] !== v[1]) differ++;
  check(a.size === b.size && differ === 0, `history + live: ${differ} buckets differ, ${b.size} vs ${a.size}`);
  page.mergeHistory(h, 0.01, ["value"]);
  const c = buckets(page);
  let again = 0;
  for (const [k, v] of b) if (c.get(k)[0] !== v[0] || c.get(k)[1] !== v[1]) again++;
  check(again === 0, `merging the same history twice changed ${again} buckets`);
  const times = page.bucketTimes(0, 6);
  const gap = Math.max(...times.slice(1).map((t, i) => t - times[i]));
  check(gap < 0.0101, `history + live: a gap of ${gap} s`);
}

// Polling: answers every 0.1 s for the last 0.25 s, each cut mid-bucket at its own
// snapshot time, merged one after another: the same buckets and count as all samples.
{
  const all = new Envelope(["value"]);
  feed(all, samples(0, 4));
  const page = new Envelope(["value"]);
  for (let now = 0.0137; now < 4; now += 0.1003) {
    const from = Math.floor(Math.max(0, now - 0.25) / 0.01) * 0.01; // the server sends whole buckets from here
    page.mergeHistory(history(samples(from, now), 0.01), 0.01, ["value"]);
  }
  page.mergeHistory(history(samples(3.8, 4), 0.01), 0.01, ["value"]);
  const a = buckets(all), b = buckets(page);
  let differ = 0;
  for (const [k, v] of a) if (!b.has(k) || b.get(k)[0] !== v[0] || b.get(k)[1] !== v[1]) differ++;
  check(a.size === b.size && differ === 0, `polling: ${differ} buckets differ, ${b.size} vs ${a.size}`);
  check(page.total === all.total, `polling: total ${page.total}, want ${all.total}`);
}

// A coarser server grid (0.02 s): the store moves to it; no gap, no lost extreme.
{
  const page = new Envelope(["value"]);
  feed(page, samples(3.5, 6));
  page.mergeHistory(history(samples(0, 4.0), 0.02), 0.02, ["value"]);
  check(page.w === 0.02, `the store kept its grid ${page.w} instead of the server's 0.02`);
  const times = page.bucketTimes(0, 6);
  const gap = Math.max(...times.slice(1).map((t, i) => t - times[i]));
  check(times[0] === 0 && gap < 0.0201 && times[times.length - 1] > 5.97, `regrid: from ${times[0]} to ${times[times.length - 1]}, worst gap ${gap}`);
  let lo = Infinity, hi = -Infinity, wantLo = Infinity, wantHi = -Infinity;
  for (const [, [mn, mx]] of buckets(page)) [lo, hi] = [Math.min(lo, mn), Math.max(hi, mx)];
  for (const t of samples(0, 6)) [wantLo, wantHi] = [Math.min(wantLo, signal(t)), Math.max(wantHi, signal(t))];
  check(lo === wantLo && hi === wantHi, `regrid: extremes ${lo}..${hi}, want ${wantLo}..${wantHi}`);
}

// Fixed memory, the window only.
{
  const env = new Envelope(["value"]);
  const bytes = env.bytes();
  feed(env, samples(0, 100));
  const times = env.bucketTimes();
  check(env.bytes() === bytes && bytes === Math.ceil((WINDOW_S + SLACK_S) / 0.01) * (8 + 4 + 16), `memory ${env.bytes()} bytes, was ${bytes}`);
  check(times[times.length - 1] - times[0] <= WINDOW_S + SLACK_S, `keeps ${times[times.length - 1] - times[0]} s`);
  check(env.total === samples(0, 100).length && env.stale === 0, `total ${env.total}, stale ${env.stale}`);
  const i = env.slot(10); // far older than the ring holds
  check(i === -1 && env.stale === 1, "a message older than the ring is not counted stale");
}

// A prediction is drawn at its target time.
{
  const env = new Envelope(["value", "t_target"], 0.01, "t_target");
  for (const t of samples(1, 2)) {
    const i = env.slot(t);
    env.put(0, i, signal(t + 0.15));
    env.put(1, i, t + 0.15);
  }
  const times = env.bucketTimes();
  check(Math.abs(times[0] - 1.15) < 0.01 && Math.abs(env.drawnEnd() - 2.15) < 0.001, `prediction drawn from ${times[0]}, ends ${env.drawnEnd()}`);
}

if (failures) process.exit(1);
console.log("PASS");
