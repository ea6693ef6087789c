// The dashboard's time series store (imported by app.js, unit-tested by
// tests/server/browser/envelope_test.mjs): min and max per field per time bucket, the
// shape of GET /api/history, in a fixed ring.
export const WINDOW_S = 30; // the longest window shown, and what is asked of /api/history
export const BUCKET_S = 0.01; // the server's default history_bucket; replaced by the server's own
export const SLACK_S = 2; // ring room beyond the window: predictions lead by their horizon

/// Min/max per field over time buckets [k*w, (k+1)*w) of capture time, in a ring
/// addressed by k mod capacity (a slot whose key is not k holds an older bucket, or
/// nothing). `xField` names a field whose bucket mid-point is where the bucket is drawn
/// (a prediction's t_target); otherwise it is drawn at the bucket's middle.
export class Envelope {
  constructor(fields, bucketS = BUCKET_S, xField = null) {
    this.fields = fields;
    this.xf = xField === null ? -1 : fields.indexOf(xField);
    this.total = 0; // messages counted into the buckets (live, or by the history's counts)
    this.stale = 0; // live messages older than the ring holds, not shown
    this.reset(bucketS);
  }
  reset(bucketS) {
    this.w = bucketS;
    this.cap = Math.ceil((WINDOW_S + SLACK_S) / bucketS);
    this.key = new Float64Array(this.cap).fill(-Infinity);
    this.n = new Uint32Array(this.cap);
    this.min = this.fields.map(() => new Float64Array(this.cap));
    this.max = this.fields.map(() => new Float64Array(this.cap));
    this.last = -Infinity; // newest capture time (live or history)
    this.lastX = -Infinity; // newest value of the x field (a prediction's newest t_target)
  }
  bytes() {
    return this.cap * (8 + 4 + 16 * this.fields.length);
  }
  /// The slot of bucket k, emptied if it held an older bucket; -1 when k is older than the slot's.
  slotOf(k) {
    const i = ((k % this.cap) + this.cap) % this.cap;
    const cur = this.key[i];
    if (cur === k) return i;
    if (cur > k) return -1;
    this.key[i] = k;
    this.n[i] = 0;
    for (let f = 0; f < this.fields.length; f++) {
      this.min[f][i] = Infinity;
      this.max[f][i] = -Infinity;
    }
    return i;
  }
  /// The per-message work: one bucket update (call put() for each field with the slot).
  slot(t) {
    const i = this.slotOf(Math.floor(t / this.w));
    if (i < 0) {
      this.stale++;
      return -1;
    }
    this.n[i]++;
    this.total++;
    if (t > this.last) this.last = t;
    return i;
  }
  put(f, i, v) {
    // NaN compares false both ways and is left out.
    if (v < this.min[f][i]) this.min[f][i] = v;
    if (v > this.max[f][i]) this.max[f][i] = v;
    if (f === this.xf && v > this.lastX) this.lastX = v;
  }
  /// The newest time drawn: a prediction's reaches its horizon past the newest capture time.
  drawnEnd() {
    return Math.max(this.last, this.lastX);
  }
  /// Merges one topic of a GET /api/history response; `source` maps each of our fields to
  /// the response's field name.
  ///
  /// Why merging is exact: the page merges answers that overlap (each poll asks for a little
  /// more than the seconds since the last, and the newest bucket of an answer is usually
  /// still filling), and the same holds for live messages merged with a history. A bucket
  /// in both holds the min/max of two overlapping sets of the same bucket's messages (a
  /// later answer's bucket is a superset of an earlier one's), and min/max of the union is
  /// min(min), max(max): merging is idempotent, counting an overlap twice changes nothing.
  /// That holds only for whole buckets on the same grid; our grid is the server's
  /// (k = t / bucket_s, from t = 0). If the server's bucket differs from ours, the ring is
  /// rebuilt on its grid: our buckets that end before the answer's newest bucket ends are
  /// dropped (the answer holds those messages, when it reaches back that far), newer ones
  /// are moved whole into the new bucket holding their start (drawn at most one old bucket
  /// width early). The count n is not idempotent: a bucket keeps the larger of the two
  /// counts (exact for a later answer, a lower bound for live plus history), and `total`
  /// grows by what that adds.
  mergeHistory(h, bucketS, source) {
    if (!h.t.length) return;
    const histEnd = h.t[h.t.length - 1] + bucketS;
    if (Math.abs(bucketS - this.w) > 1e-12) this.#regrid(bucketS, histEnd);
    const cols = this.fields.map((_, f) => [h.min[source[f]], h.max[source[f]]]);
    for (let j = 0; j < h.t.length; j++) {
      const i = this.slotOf(Math.round(h.t[j] / this.w));
      if (i < 0) continue;
      if (h.n[j] > this.n[i]) {
        this.total += h.n[j] - this.n[i];
        this.n[i] = h.n[j];
      }
      for (let f = 0; f < cols.length; f++) {
        const [mn, mx] = cols[f];
        if (!mn) continue;
        this.put(f, i, mn[j]);
        this.put(f, i, mx[j]);
      }
    }
    this.last = Math.max(this.last, histEnd - 1e-9);
  }
  #regrid(bucketS, histEnd) {
    const old = { w: this.w, cap: this.cap, key: this.key, n: this.n, min: this.min, max: this.max };
    const last = this.last, lastX = this.lastX;
    this.reset(bucketS);
    for (let s = 0; s < old.cap; s++) {
      if (!old.n[s] || old.key[s] * old.w + old.w <= histEnd) continue;
      const i = this.slotOf(Math.floor((old.key[s] * old.w) / bucketS + 1e-9));
      if (i < 0) continue;
      this.n[i] += old.n[s];
      for (let f = 0; f < this.fields.length; f++) {
        this.put(f, i, old.min[f][s]);
        this.put(f, i, old.max[f][s]);
      }
    }
    this.last = last;
    this.lastX = lastX;
  }
  /// Merges field f of every bucket drawn in [t0, t0 + cw * lo.length) into its column:
  /// lo/hi are min/max (times scale), null where a column has no data.
  columns(f, t0, cw, scale, lo, hi) {
    const ncol = lo.length, mn = this.min[f], mx = this.max[f];
    const half = this.w / 2;
    for (let i = 0; i < this.cap; i++) {
      if (!this.n[i] || !(mn[i] <= mx[i])) continue;
      const x = this.xOf(i, half);
      const c = Math.floor((x - t0) / cw);
      if (c < 0 || c >= ncol) continue;
      const a = mn[i] * scale, b = mx[i] * scale;
      const l = Math.min(a, b), h = Math.max(a, b);
      if (lo[c] === null || l < lo[c]) lo[c] = l;
      if (hi[c] === null || h > hi[c]) hi[c] = h;
    }
  }
  /// Where bucket i is drawn: the mid-point of its x field, else start + offset.
  xOf(i, offset) {
    const xf = this.xf;
    if (xf >= 0 && this.min[xf][i] <= this.max[xf][i]) return (this.min[xf][i] + this.max[xf][i]) / 2;
    return this.key[i] * this.w + offset;
  }
  /// Sorted times (where drawn, s) of the non-empty buckets in [t0, t1]: for the browser test.
  bucketTimes(t0 = -Infinity, t1 = Infinity) {
    const out = [];
    for (let i = 0; i < this.cap; i++) {
      if (!this.n[i]) continue;
      const x = this.xOf(i, 0);
      if (x >= t0 && x <= t1) out.push(x);
    }
    return out.sort((a, b) => a - b);
  }
}
