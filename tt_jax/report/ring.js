// The ring player of a perceptual crossing run's report (tt_jax/report/ring.py). This script follows the part of
// player.js before its games (helpers, plots, playback and the page: el, fmt, linePlot, Playback, startReport,
// ...), which page.py puts in front of it, so that both reports' overviews are drawn by the same code.

const OBJECT = "#2ca02c";
const SHADE = { a: "#f4a3a3", b: "#9ecae1" };  // a shadow: its agent's colour, lighter
const RING_TRAIL = 40;  // steps of fading trail behind each agent
const WHO = ["a", "b"];

// ---- the trials ----------------------------------------------------------------------------------------------

// Positions from the page's fixed-point, delta-coded form (ring.py ring_coded): the running sum of the unrolled
// path, modulo the ring's length.
function decodeRing(deltas, scale, length) {
  const out = new Float64Array(deltas.length); let acc = 0;
  deltas.forEach((d, i) => { acc += d; out[i] = ((acc / scale) % length + length) % length; });
  return out;
}

// The shorter way round the ring (tt_jax.pce.model.dynamics.ring_distance).
function ringDistance(p, q, length) { const d = Math.abs(p - q); return Math.min(length - d, d); }

function decodeTrial(t, data) {
  const { position } = data.scales, { length } = data.game;
  const ring = d => d === null ? null : decodeRing(d, position, length);
  const trial = { number: t.trial, performance: t.performance, reverse: t.reverse, objects: t.objects,
                  a: ring(t.a), b: ring(t.b), shadow: { a: ring(t.shadow_a), b: ring(t.shadow_b) },
                  flags: Int32Array.from(t.flags), T: t.flags.length };
  trial.distance = trial.a.map((p, i) => ringDistance(p, trial.b[i], length));
  // sensorBefore[who][s]: steps with that agent's sensor on among the first s
  trial.sensorBefore = WHO.map((_, w) => { const c = new Int32Array(trial.T + 1);
    for (let s = 0; s < trial.T; s++) c[s + 1] = c[s] + sensorOn(trial, w, s, data); return c; });
  return trial;
}

// Per step s: agent w's sensor (model.touch) and what it touched (data.game.contacts: partner, shadow, object).
const sensorOn = (trial, w, s, data) => (trial.flags[s] >> (w * data.game.agent_bits)) & 1;
const touched = (trial, w, s, data) => data.game.contacts.filter((_, c) => (trial.flags[s] >> (w * data.game.agent_bits + 1 + c)) & 1);

// What agent w felt, in words.
function feltText(trial, w, s, data) {
  const other = WHO[1 - w].toUpperCase(), names = { partner: `${other}'s body`, shadow: `${other}'s shadow`, object: "an object" };
  const felt = touched(trial, w, s, data);
  return sensorOn(trial, w, s, data) ? felt.map(c => names[c]).join(" and ") || "something" : "nothing";
}

class RingPlayer extends Playback {
  constructor(data, onGeneration) {
    super();
    this.data = data; this.onGeneration = onGeneration;
    this.games = data.games; this.cache = new Map();
    this.state = { index: this.games.generations.length - 1, trial: 0, s: 0, playing: false };
    this.ring = document.getElementById("ring"); this.strips = document.getElementById("strips");
    this.slider = document.getElementById("time"); this.select = document.getElementById("generation");
    this.trialSelect = document.getElementById("trial");
    this.lastStep = this.games.steps - 1;  // one position per step
    this.games.generations.forEach(g => el("option", { value: g }, this.select, String(g)));
    this.select.addEventListener("change", () => this.choose(this.games.generations.indexOf(Number(this.select.value))));
    this.trialSelect.addEventListener("change", () => { this.state.trial = Number(this.trialSelect.value); this.load(); });
    this.wirePlayback();
    this.select.value = String(this.games.generations[this.state.index]);
    this.load();
  }

  trial(index, j) {
    const key = `${index}:${j}`;
    if (!this.cache.has(key)) this.cache.set(key, decodeTrial(this.games.pairs[index].trials[j], this.data));
    return this.cache.get(key);
  }

  choose(index) {
    if (index < 0) return;
    this.state.index = index; this.select.value = String(this.games.generations[index]); this.load();
  }

  // The generation or the trial changed: the trial menu (its performances are this generation's), the strips.
  load() {
    const { index, trial } = this.state, pair = this.games.pairs[index];
    this.trialSelect.textContent = "";
    pair.trials.forEach((t, j) => el("option", { value: j }, this.trialSelect, `${t.trial} (performance ${fmt(t.performance)})`));
    this.trialSelect.value = String(trial);
    this.current = this.trial(index, trial);
    this.drawStrips();
    this.onGeneration(this.games.generations[index]);
    this.seek(this.state.s);
  }

  seek(s) {
    this.state.s = Math.max(0, Math.min(this.games.steps - 1, s));
    this.slider.value = this.state.s;
    this.drawRing(); this.drawCursor(); this.showStats();
  }

  // Ring position p on the track of radius r: 0 at the top, growing clockwise.
  point(p, r) {
    const t = this.angle(p);
    return [this.ring.width / 2 + r * Math.cos(t), this.ring.height / 2 + r * Math.sin(t)];
  }
  angle(p) { return -Math.PI / 2 + 2 * Math.PI * p / this.data.game.length; }

  // A body of the game (agent, shadow, object) as the arc it covers, width / 2 either side of its centre: two
  // bodies of the two tracks touch (model.touch: centres within width) exactly where their arcs overlap.
  body(ctx, p, r, colour, thickness = 10) {
    const half = this.data.game.width / 2;
    ctx.strokeStyle = colour; ctx.lineWidth = thickness; ctx.lineCap = "butt";
    ctx.beginPath(); ctx.arc(this.ring.width / 2, this.ring.height / 2, r, this.angle(p - half), this.angle(p + half)); ctx.stroke();
  }

  drawRing() {
    const ctx = this.ring.getContext("2d"), trial = this.current, s = this.state.s, g = this.data.game;
    const W = this.ring.width, H = this.ring.height, R = Math.min(W, H) / 2 - 70;
    const track = { a: R - 24, b: R + 24 };  // each agent's world: its body, its shadow, the object it feels
    ctx.clearRect(0, 0, W, H);
    ctx.lineCap = "butt"; ctx.textAlign = "center"; ctx.textBaseline = "middle"; ctx.font = "11px sans-serif";
    for (const who of WHO) {
      ctx.strokeStyle = "#ddd"; ctx.lineWidth = 10;
      ctx.beginPath(); ctx.arc(W / 2, H / 2, track[who], 0, 2 * Math.PI); ctx.stroke();
    }
    // Ring positions round the outside.
    ctx.fillStyle = "#777"; ctx.strokeStyle = "#999"; ctx.lineWidth = 1;
    for (const t of ticks(0, g.length, 12).filter(t => t < g.length)) {
      const [x0, y0] = this.point(t, track.b + 8), [x1, y1] = this.point(t, track.b + 14), [tx, ty] = this.point(t, track.b + 26);
      ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke(); ctx.fillText(fmt(t), tx, ty);
    }
    // Objects: object i faces agent i (on its track); otherwise every agent feels every object.
    trial.objects.forEach((p, i) => {
      for (const [w, who] of WHO.entries()) if (!g.objects_facing_agents || i === w) this.body(ctx, p, track[who], OBJECT);
    });
    const felt = WHO.map((_, w) => sensorOn(trial, w, s, this.data));
    for (const [w, who] of WHO.entries()) {
      const p = trial[who][s], r = track[who];
      if (trial.shadow[who]) this.body(ctx, trial.shadow[who][s], r, SHADE[who]);
      // The last RING_TRAIL steps, fading with age.
      ctx.fillStyle = AGENT[who];
      for (let i = Math.max(0, s - RING_TRAIL); i < s; i++) {
        ctx.globalAlpha = 0.5 * (1 - (s - i) / RING_TRAIL);
        const [x, y] = this.point(trial[who][i], r); ctx.beginPath(); ctx.arc(x, y, 2, 0, 2 * Math.PI); ctx.fill();
      }
      ctx.globalAlpha = 1;
      const [x, y] = this.point(p, r);
      if (felt[w]) {  // its sensor is on: a golden halo, and a spoke across both tracks
        ctx.fillStyle = "rgba(255, 190, 0, 0.6)"; ctx.beginPath(); ctx.arc(x, y, 13, 0, 2 * Math.PI); ctx.fill();
        const [x0, y0] = this.point(p, track.a - 12), [x1, y1] = this.point(p, track.b + 12);
        ctx.strokeStyle = "rgba(200, 140, 0, 0.9)"; ctx.lineWidth = 1.5; ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
      }
      this.body(ctx, p, r, AGENT[who], 12);
      ctx.fillStyle = AGENT[who]; ctx.beginPath(); ctx.arc(x, y, 5, 0, 2 * Math.PI); ctx.fill();
      const [lx, ly] = this.point(p, who === "a" ? r - 22 : r + 40);
      ctx.fillStyle = "#000"; ctx.font = "bold 12px sans-serif"; ctx.fillText(who.toUpperCase(), lx, ly); ctx.font = "11px sans-serif";
    }
    // In the middle: the step and how far apart the two agents are (what DISTANCE scores).
    ctx.fillStyle = "#333"; ctx.font = "13px sans-serif";
    ctx.fillText(`step ${s}`, W / 2, H / 2 - 10);
    ctx.fillText(`A–B ${fmt(trial.distance[s])} apart`, W / 2, H / 2 + 10);
  }

  // The two sensors (coloured by what they touched) and the agents' distance over the whole trial, drawn once
  // per trial; the cursor on top.
  drawStrips() {
    const c = document.createElement("canvas"); c.width = this.strips.width; c.height = this.strips.height;
    const ctx = c.getContext("2d"), trial = this.current, T = trial.T, left = this.stripLeft = 110, W = c.width - left - 8;
    const x = t => left + t / Math.max(T - 1, 1) * W, g = this.data.game;
    ctx.fillStyle = "#fcfcfc"; ctx.fillRect(0, 0, c.width, c.height);
    ctx.font = "11px sans-serif"; ctx.textBaseline = "middle";
    WHO.forEach((who, w) => {
      const y = 6 + w * 18, other = WHO[1 - w], colour = { partner: AGENT[other], shadow: SHADE[other], object: OBJECT };
      ctx.fillStyle = "#333"; ctx.fillText(`${who.toUpperCase()}'s sensor`, 4, y + 6);
      ctx.fillStyle = "#eee"; ctx.fillRect(left, y, W, 12);
      for (let t = 0; t < T; t++) if (sensorOn(trial, w, t, this.data)) {
        const what = touched(trial, w, t, this.data)[0];
        ctx.fillStyle = colour[what] || "#000"; ctx.fillRect(x(t), y, Math.max(W / T, 1), 12);
      }
    });
    const top = 6 + 2 * 18 + 6, height = c.height - top - 16, half = g.length / 2;
    const py = d => top + height - d / half * height;
    ctx.fillStyle = "#333"; ctx.fillText("A–B distance", 4, top + height / 2); ctx.fillStyle = "#888";
    ctx.fillText(`0 – ${fmt(half)}`, 4, top + height / 2 + 12);
    ctx.fillStyle = "#f4f4f4"; ctx.fillRect(left, top, W, height);
    ctx.strokeStyle = "#999"; ctx.setLineDash([3, 3]); ctx.beginPath(); ctx.moveTo(left, py(g.width)); ctx.lineTo(left + W, py(g.width)); ctx.stroke();
    ctx.setLineDash([]); ctx.strokeStyle = "#333"; ctx.lineWidth = 1; ctx.beginPath();
    trial.distance.forEach((d, t) => t ? ctx.lineTo(x(t), py(d)) : ctx.moveTo(x(t), py(d)));
    ctx.stroke();
    ctx.fillStyle = "#555"; ctx.textBaseline = "alphabetic"; ctx.textAlign = "center";
    for (const t of ticks(0, T - 1, 10)) ctx.fillText(t, x(t), c.height - 2);
    this.stripImage = c;
  }

  drawCursor() {
    const ctx = this.strips.getContext("2d");
    const x = this.stripLeft + this.state.s / Math.max(this.games.steps - 1, 1) * (this.strips.width - this.stripLeft - 8);
    ctx.drawImage(this.stripImage, 0, 0);
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1.5; ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, this.strips.height - 12); ctx.stroke();
  }

  showStats() {
    const trial = this.current, s = this.state.s, g = this.data.game, pair = this.games.pairs[this.state.index];
    const facing = WHO.map((who, w) => `${who.toUpperCase()} faces ${trial.reverse[w] ? "out" : "in"}`).join(", ");
    const rows = [
      ["generation", this.games.generations[this.state.index], "generation"],
      ["pair's performance", `${fmt(pair.performance)} (${g.aggregation} of ${pair.trial_performance.length} trials' ${g.function})`,
       "performance", pair.performance],
      ["trial", `${trial.number} of ${g.num_trials} (${facing})`, "trial", trial.number],
      ["trial's performance", fmt(trial.performance), "trial-performance", trial.performance],
      ["step", `${s} of ${trial.T}`, "step", s],
      ["A–B distance", fmt(trial.distance[s]), "distance", trial.distance[s]],
      ["A senses", feltText(trial, 0, s, this.data), "touch-a", sensorOn(trial, 0, s, this.data)],
      ["B senses", feltText(trial, 1, s, this.data), "touch-b", sensorOn(trial, 1, s, this.data)],
      ["steps touching so far A / B", `${trial.sensorBefore[0][s + 1]} / ${trial.sensorBefore[1][s + 1]}`, "touches"],
    ];
    const box = document.getElementById("stats"); box.textContent = "";
    const t = el("table", {}, box);
    for (const [name, text, id, value] of rows) {
      const tr = el("tr", {}, t); el("td", {}, tr, name);
      const td = el("td", { id: `stat-${id}` }, tr, String(text));
      if (id.startsWith("touch-") && value) td.className = "touch";
      if (value !== undefined) td.dataset.value = String(value);  // full precision, for checks
    }
    const shadows = g.no_shadow ? "no shadows" : `light arcs: the shadows, ${fmt(g.shadow_delta)} behind their agents`;
    el("p", { class: "hint" }, box, `Inner track A's world, outer B's: each agent touches its partner's body and ` +
       `shadow across the tracks, and its object (green) on its own. Arcs: ${fmt(g.width)} wide, so two bodies ` +
       `touch where their arcs overlap; ${shadows}; golden halo: that agent's sensor is on. Keys: space, left, right.`);
  }
}

// ---- the page (player.js's showReport draws the overview and analyses) -------------------------------------

startReport(
  (data, constant) => { const run = data.run, g = data.game;
    return `perceptual crossing · seed ${run.seed} · ${run.generations} generations archived · ${g.structure} · ` +
      `ring ${fmt(g.length)}, touch within ${fmt(g.width)}, ` + (g.no_shadow ? "no shadows" : `shadows ${fmt(g.shadow_delta)} behind`) +
      ` · ${g.num_trials} trials of ${g.num_steps} steps, ${g.function} aggregated by ${g.aggregation} · ` + constant +
      `player: ${data.games.generations.length} generations' best pairs, trials ${data.games.trials.join(", ")}`; },
  data => `No analysis in ${data.run.analysis} yet.`,
  (data, onGeneration) => new RingPlayer(data, onGeneration));
