"use strict";
// The report's page: decodes the run's numbers (zlib-compressed JSON inline, see tt_jax/report/page.py), draws
// the overview's plots as SVG and plays a generation's game on a canvas. No library and nothing fetched, so the
// file works from disk, offline.

const SVG = "http://www.w3.org/2000/svg";
const COLOURS = ["#d62728", "#1f77b4", "#ff9896", "#9ecae1", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
                 "#7f7f7f", "#bcbd22", "#17becf", "#ff7f0e"];
const AGENT = { a: "#d62728", b: "#1f77b4" };
const LABEL_COLOURS = { "regular": "#2ca02c", "chaotic": "#ff7f0e", "no turn-taking": "#c7c7c7" };
const TRAIL = 150; // steps of fading trail behind each agent

// ---- small helpers -----------------------------------------------------------------------------------------

function el(tag, attrs = {}, parent = null, text = null) {
  const node = tag.startsWith("svg:") ? document.createElementNS(SVG, tag.slice(4)) : document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== null) node.textContent = text;
  if (parent) parent.appendChild(node);
  return node;
}

function fmt(v, digits = 3) {
  if (v === null || v === undefined || Number.isNaN(v)) return "–";
  if (Number.isInteger(v)) return String(v);
  const a = Math.abs(v);
  return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(2) : String(Number(v.toPrecision(digits)));
}

function extent(arrays) {
  let lo = Infinity, hi = -Infinity;
  for (const arr of arrays) for (const v of arr) if (v !== null && Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (lo === Infinity) return [0, 1];
  if (lo === hi) return [lo - 0.5, hi + 0.5];
  return [lo, hi];
}

// About n round tick values covering [lo, hi].
function ticks(lo, hi, n = 5) {
  const raw = (hi - lo) / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map(m => m * mag).find(s => s >= raw);
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) out.push(Math.abs(t) < step * 1e-9 ? 0 : t);
  return out;
}

function figure(parent, title) {
  const fig = el("figure", {}, parent);
  el("figcaption", {}, fig, title);
  return fig;
}

function legend(fig, entries) {
  const box = el("div", { class: "legend" }, fig);
  for (const [name, colour] of entries) {
    const item = el("span", {}, box);
    el("i", { style: `background:${colour}` }, item);
    item.appendChild(document.createTextNode(name));
  }
}

// ---- plots ---------------------------------------------------------------------------------------------------

// An SVG frame with axes over [x0, x1] x [y0, y1]; returns the scales and the svg to draw into.
function axes(fig, xr, yr, xlabel, ylabel, width = 380, height = 200, yTicks = true) {
  const m = { l: 52, r: 10, t: 8, b: 34 };
  const svg = el("svg:svg", { width, height, viewBox: `0 0 ${width} ${height}` }, fig);
  const sx = v => m.l + (v - xr[0]) / (xr[1] - xr[0]) * (width - m.l - m.r);
  const sy = v => height - m.b - (v - yr[0]) / (yr[1] - yr[0]) * (height - m.t - m.b);
  el("svg:rect", { x: m.l, y: m.t, width: width - m.l - m.r, height: height - m.t - m.b, fill: "none", stroke: "#999" }, svg);
  for (const t of ticks(xr[0], xr[1], 6)) {
    el("svg:line", { x1: sx(t), x2: sx(t), y1: height - m.b, y2: height - m.b + 4, stroke: "#999" }, svg);
    el("svg:text", { x: sx(t), y: height - m.b + 14, "text-anchor": "middle" }, svg, fmt(t));
  }
  for (const t of yTicks ? ticks(yr[0], yr[1], 4) : []) {
    el("svg:line", { x1: m.l - 4, x2: m.l, y1: sy(t), y2: sy(t), stroke: "#999" }, svg);
    el("svg:text", { x: m.l - 6, y: sy(t) + 3, "text-anchor": "end" }, svg, fmt(t));
  }
  el("svg:text", { x: (m.l + width - m.r) / 2, y: height - 4, "text-anchor": "middle" }, svg, xlabel);
  el("svg:text", { x: 11, y: (m.t + height - m.b) / 2, "text-anchor": "middle",
                   transform: `rotate(-90 11 ${(m.t + height - m.b) / 2})` }, svg, ylabel || "");
  return { svg, sx, sy, m, width, height, xr };
}

// A vertical marker line (the player's generation) that can be moved, and clicks reported as x values.
function interactive(ax, onClick) {
  const marker = el("svg:line", { y1: ax.m.t, y2: ax.height - ax.m.b, stroke: "#555", "stroke-dasharray": "3 2",
                                  visibility: "hidden" }, ax.svg);
  if (onClick) {
    ax.svg.style.cursor = "pointer";
    ax.svg.addEventListener("click", ev => {
      const box = ax.svg.getBoundingClientRect();
      const px = (ev.clientX - box.left) * ax.width / box.width;
      onClick(ax.xr[0] + (px - ax.m.l) / (ax.width - ax.m.l - ax.m.r) * (ax.xr[1] - ax.xr[0]));
    });
  }
  return x => {
    const inside = x >= ax.xr[0] && x <= ax.xr[1];
    marker.setAttribute("visibility", inside ? "visible" : "hidden");
    if (inside) { marker.setAttribute("x1", ax.sx(x)); marker.setAttribute("x2", ax.sx(x)); }
  };
}

// A's and B's fitness and turn performance red and blue (means lighter), others from the palette; many curves (e.g. one per generation) a
// gradient from early (light) to late (dark).
function seriesColours(series) {
  const n = series.length;
  if (n > COLOURS.length) return series.map((s, i) => `hsl(220, 60%, ${80 - 60 * i / (n - 1)}%)`);
  return series.map((s, i) => {
    const agent = /^(best_fitness|mean_fitness|turn_performance)_([ab])$/.exec(s.name), mean = s.name.startsWith("mean");
    if (agent) return agent[2] === "a" ? (mean ? "#ff9896" : AGENT.a) : (mean ? "#9ecae1" : AGENT.b);
    return COLOURS[(i + 4) % COLOURS.length];
  });
}

// Curves sharing one x; null values break a curve. Returns a function that moves the marker.
function linePlot(parent, spec, onClick = null) {
  const fig = figure(parent, spec.title);
  const ys = spec.series.map(s => s.y).concat(spec.hline != null ? [[spec.hline]] : []);
  const ax = axes(fig, spec.xrange || extent([spec.x]), extent(ys), spec.xlabel, spec.ylabel);
  const colours = seriesColours(spec.series);
  spec.series.forEach((s, i) => {
    const colour = colours[i];
    let d = "", pen = "M";
    s.y.forEach((v, j) => {
      if (v === null || spec.x[j] === null) { pen = "M"; return; }
      d += `${pen}${ax.sx(spec.x[j]).toFixed(1)},${ax.sy(v).toFixed(1)}`;
      pen = "L";
    });
    el("svg:path", { d, fill: "none", stroke: colour, "stroke-width": 1.2 }, ax.svg);
    if (spec.x.length < 40) s.y.forEach((v, j) => v !== null && el("svg:circle", { cx: ax.sx(spec.x[j]), cy: ax.sy(v), r: 2, fill: colour }, ax.svg));
  });
  if (spec.hline != null) el("svg:line", { x1: ax.m.l, x2: ax.width - ax.m.r, y1: ax.sy(spec.hline), y2: ax.sy(spec.hline),
                                         stroke: "#888", "stroke-dasharray": "4 3" }, ax.svg);
  const entries = spec.series.map((s, i) => [s.name, colours[i]]);
  legend(fig, entries.length > COLOURS.length ? [entries[0], ["…", "#fff"], entries[entries.length - 1]] : entries);
  return interactive(ax, onClick);
}

// One coloured cell per classified generation, reaching halfway to its neighbours.
function labelPlot(parent, spec, xrange, onClick = null) {
  const fig = figure(parent, spec.title);
  const ax = axes(fig, xrange, [0, 1], "generation", "", 380, 80, false);
  const x = spec.x;
  x.forEach((g, i) => {
    const left = i > 0 ? (x[i - 1] + g) / 2 : Math.max(xrange[0], g - 0.5);
    const right = i < x.length - 1 ? (g + x[i + 1]) / 2 : Math.min(xrange[1], g + 0.5);
    el("svg:rect", { x: ax.sx(left), y: ax.sy(1), width: Math.max(ax.sx(right) - ax.sx(left), 1), height: ax.sy(0) - ax.sy(1),
                     fill: LABEL_COLOURS[spec.labels[i]] || "#000" }, ax.svg);
  });
  legend(fig, spec.categories.map(c => [`${c} (${spec.labels.filter(l => l === c).length})`, LABEL_COLOURS[c]]));
  return interactive(ax, onClick);
}

// A colour for v in [0, 1]: dark blue, through teal, to yellow.
function colourMap(v) {
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const f = Math.min(Math.max(v, 0), 1) * (stops.length - 1), i = Math.min(Math.floor(f), stops.length - 2), t = f - i;
  return `rgb(${stops[i].map((c, k) => Math.round(c + t * (stops[i + 1][k] - c))).join(",")})`;
}

function heatmap(parent, spec) {
  const fig = figure(parent, spec.title);
  const size = 300, m = 48, canvas = el("canvas", { width: size + m + 110, height: size + m }, fig);
  const ctx = canvas.getContext("2d"), [lo, hi] = extent(spec.z), nx = spec.x.length, ny = spec.y.length;
  const cw = size / nx, ch = size / ny;
  spec.z.forEach((row, i) => row.forEach((v, j) => {
    ctx.fillStyle = v === null ? "#fff" : colourMap((v - lo) / (hi - lo));
    ctx.fillRect(m + j * cw, size - (i + 1) * ch, Math.ceil(cw), Math.ceil(ch));  // A's generations upwards
  }));
  ctx.fillStyle = "#333"; ctx.font = "10px sans-serif"; ctx.textAlign = "center";
  const every = n => Math.max(1, Math.ceil(n / 6));
  spec.x.forEach((g, j) => j % every(nx) === 0 && ctx.fillText(g, m + (j + 0.5) * cw, size + 12));
  ctx.textAlign = "right";
  spec.y.forEach((g, i) => i % every(ny) === 0 && ctx.fillText(g, m - 4, size - (i + 0.5) * ch + 3));
  ctx.textAlign = "center";
  ctx.fillText(spec.xlabel, m + size / 2, size + 28);
  ctx.save(); ctx.translate(10, size / 2); ctx.rotate(-Math.PI / 2); ctx.fillText(spec.ylabel, 0, 0); ctx.restore();
  for (let k = 0; k < 50; k++) { ctx.fillStyle = colourMap(k / 49); ctx.fillRect(m + size + 12, size - (k + 1) * size / 50, 12, size / 50 + 1); }
  ctx.fillStyle = "#333"; ctx.textAlign = "left";
  ctx.fillText(fmt(hi), m + size + 28, 10); ctx.fillText(fmt(lo), m + size + 28, size); ctx.fillText(spec.zlabel, m + size + 4, size + 28);
}

function tablePanel(parent, spec) {
  const fig = figure(parent, spec.title), t = el("table", {}, fig);
  for (const [k, v] of spec.rows) { const tr = el("tr", {}, t); el("td", {}, tr, k); el("td", {}, tr, v); }
}

// ---- playback (both tasks' players) --------------------------------------------------------------------------

// What both players share: the play, step and back buttons, the time slider, seeking on the strips, the keys
// and the animation loop. A player sets lastStep (the last step it can show), slider, strips and stripLeft,
// keeps the step shown in state.s and has seek(s).
class Playback {
  wirePlayback() {
    this.slider.max = this.lastStep;
    document.getElementById("play").addEventListener("click", () => this.toggle());
    document.getElementById("step").addEventListener("click", () => { this.pause(); this.seek(this.state.s + 1); });
    document.getElementById("back").addEventListener("click", () => { this.pause(); this.seek(this.state.s - 1); });
    this.slider.addEventListener("input", () => this.seek(Number(this.slider.value)));
    const seekStrip = ev => { if (ev.buttons !== 1 && ev.type !== "click") return;
      const box = this.strips.getBoundingClientRect(), x = (ev.clientX - box.left) * this.strips.width / box.width;
      this.seek(Math.round((x - this.stripLeft) / (this.strips.width - this.stripLeft - 8) * this.lastStep)); };
    this.strips.addEventListener("click", seekStrip); this.strips.addEventListener("mousemove", seekStrip);
    document.addEventListener("keydown", ev => {
      // Leave keys to a focused control (a focused button already takes space as a click).
      if (["SELECT", "BUTTON"].includes(ev.target.tagName) || ev.target.tagName === "INPUT" && ev.target.type !== "range") return;
      if (ev.key === " ") { ev.preventDefault(); this.toggle(); }
      if (ev.key === "ArrowRight") this.seek(this.state.s + 1);
      if (ev.key === "ArrowLeft") this.seek(this.state.s - 1);
    });
  }

  toggle() { this.state.playing ? this.pause() : this.play(); }
  pause() { this.state.playing = false; document.getElementById("play").textContent = "play"; }
  play() {
    if (this.state.s >= this.lastStep) this.seek(0);
    this.state.playing = true; document.getElementById("play").textContent = "pause";
    const frame = () => {
      if (!this.state.playing) return;
      this.seek(this.state.s + Number(document.getElementById("speed").value));
      if (this.state.s >= this.lastStep) this.pause(); else requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);
  }
}

// ---- the page (both tasks' pages draw it with this code; each passes its own player) ------------------------

async function loadData() {
  const text = document.getElementById("report-data").textContent.trim();
  const bytes = Uint8Array.from(atob(text), c => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
  return JSON.parse(await new Response(stream).text());
}

// The overview, the analyses and the notes, then the task's player: makePlayer(data, onGeneration). `describe`
// ((data, constant) -> text, constant the settings that never changed) is the line under the title, `noAnalysis`
// (data -> text) the hint when no analysis was found.
async function showReport(describe, noAnalysis, makePlayer) {
  const data = await loadData();
  const run = data.run, games = data.games;
  const constant = Object.entries(data.history.constant).map(([k, v]) => `${k} ${fmt(v)}`);
  document.getElementById("meta").textContent = describe(data, constant.length ? `throughout: ${constant.join(", ")} · ` : "");
  const markers = [];
  const gens = data.history.generation, xrange = extent([gens]);
  let player = null;
  const nearest = g => { const list = games.generations; let best = 0;
    list.forEach((v, i) => { if (Math.abs(v - g) < Math.abs(list[best] - g)) best = i; }); player.choose(best); };
  for (const p of data.history.plots)
    markers.push(linePlot(document.getElementById("history"), { ...p, x: gens, xrange, xlabel: "generation", ylabel: "" }, nearest));
  const box = document.getElementById("analyses");
  for (const p of data.panels) {
    const byGeneration = p.xlabel === "generation" || p.kind === "labels";
    // Curves over generations share the overview's axis, so they line up with the history.
    if (p.kind === "lines") { const m = linePlot(box, byGeneration ? { ...p, xrange } : p, byGeneration ? nearest : null);
                              if (byGeneration) markers.push(m); }
    else if (p.kind === "labels") markers.push(labelPlot(box, p, xrange, nearest));
    else if (p.kind === "heatmap") heatmap(box, p);
    else tablePanel(box, p);
  }
  document.getElementById("analyses-hint").textContent = data.panels.length ? `From ${run.analysis}.` : noAnalysis(data);
  for (const note of data.notes) el("li", {}, document.getElementById("notes"), note);
  player = makePlayer(data, g => markers.forEach(m => m(g)));
  window.report = { data, player };
  document.body.dataset.ready = "true";  // for tests and screenshots: everything is drawn
}

// Runs the page; whatever fails is said on it.
function startReport(describe, noAnalysis, makePlayer) {
  showReport(describe, noAnalysis, makePlayer).catch(err => {
    const box = document.getElementById("error");
    box.hidden = false;
    box.textContent = `The report could not be shown: ${err}` +
      (typeof DecompressionStream === "undefined" ? " (this browser has no DecompressionStream; use a current one)" : "");
    throw err;
  });
}

// ---- the games -----------------------------------------------------------------------------------------------

// A game from the page's fixed-point, delta-coded form (see tt_jax/report/data.py encode_game).
function decodeGame(g, scales) {
  const sum = (deltas, scale) => { const out = new Float64Array(deltas.length); let acc = 0;
    deltas.forEach((d, i) => { acc += d; out[i] = acc / scale; }); return out; };
  const track = t => ({ x: sum(t.x, scales.position), y: sum(t.y, scales.position), heading: sum(t.heading, scales.heading) });
  const flags = Int32Array.from(g.flags), T = flags.length;
  const game = { a: track(g.a), b: track(g.b), flags, T,
                 errorA: Float64Array.from(g.error_a, v => v / scales.error), errorB: Float64Array.from(g.error_b, v => v / scales.error),
                 switchesBefore: new Int32Array(T + 1) };  // switchesBefore[s]: switches in the first s steps
  let turnA = 0, turnB = 0, errA = 0, errB = 0;
  for (let t = 0; t < T; t++) {
    turnA += flags[t] & 1; turnB += (flags[t] >> 1) & 1; errA += game.errorA[t]; errB += game.errorB[t];
    game.switchesBefore[t + 1] = game.switchesBefore[t] + ((flags[t] >> 4) & 1);
  }
  // The statistics of tt_jax.turn_taking.batch.replay.pair_statistics, from the per-step flags.
  game.stats = { turnPerformance: turnA * turnB / ((T / 2) * (T / 2)), switches: game.switchesBefore[T],
                 turnShareA: turnA + turnB > 0 ? turnA / (turnA + turnB) : 0.5, meanErrorA: errA / T, meanErrorB: errB / T };
  return game;
}

// Per step record t (the step that ends at position t + 1): g_a, g_b, the holder (-1 nobody, 0 a, 1 b).
const flagA = (game, t) => game.flags[t] & 1;
const flagB = (game, t) => (game.flags[t] >> 1) & 1;
const holder = (game, t) => t < 0 ? -1 : ((game.flags[t] >> 2) & 3) - 1;

class Player extends Playback {
  constructor(data, onGeneration) {
    super();
    this.data = data; this.onGeneration = onGeneration;
    this.games = data.games; this.cache = new Map();
    this.state = { index: this.games.generations.length - 1, noisy: false, s: 0, playing: false };
    this.arena = document.getElementById("arena"); this.strips = document.getElementById("strips");
    this.slider = document.getElementById("time"); this.select = document.getElementById("generation");
    this.lastStep = this.games.steps;  // positions 0 .. steps: the start and after each step
    this.games.generations.forEach((g, i) => {
      const label = data.labels[String(g)];
      el("option", { value: g }, this.select, label ? `${g} (${label})` : String(g));
    });
    document.getElementById("noise-label").textContent =
      `with the evolution's noise (±${fmt(this.games.noise)}, noise seed ${this.games.noise_seed})`;
    this.select.addEventListener("change", () => this.choose(this.games.generations.indexOf(Number(this.select.value))));
    document.getElementById("noise").addEventListener("change", ev => { this.state.noisy = ev.target.checked; this.load(); });
    this.wirePlayback();
    this.select.value = String(this.games.generations[this.state.index]);
    this.load();
  }

  game(index, noisy) {
    const key = `${index}:${noisy}`;
    if (!this.cache.has(key)) this.cache.set(key, decodeGame(this.games[noisy ? "noisy" : "noise_free"][index], this.data.scales));
    return this.cache.get(key);
  }

  choose(index) {
    if (index < 0) return;
    this.state.index = index; this.select.value = String(this.games.generations[index]); this.load();
  }

  // The current game changed: new view box (shared by the noisy and noise-free games, so the toggle keeps
  // the scale), new strips.
  load() {
    const { index, noisy } = this.state;
    this.current = this.game(index, noisy);
    const both = [this.game(index, false), this.game(index, true)];
    const [x0, x1] = extent(both.flatMap(g => [g.a.x, g.b.x])), [y0, y1] = extent(both.flatMap(g => [g.a.y, g.b.y]));
    const pad = this.data.game.rear_scope_r * 0.5, W = this.arena.width, H = this.arena.height;
    this.k = Math.min(W / (x1 - x0 + 2 * pad), H / (y1 - y0 + 2 * pad));
    this.cx = (x0 + x1) / 2; this.cy = (y0 + y1) / 2;
    this.drawStrips();
    this.onGeneration(this.games.generations[index]);
    this.seek(this.state.s);
  }

  toCanvas(x, y) {  // world y points up
    return [this.arena.width / 2 + (x - this.cx) * this.k, this.arena.height / 2 - (y - this.cy) * this.k];
  }

  seek(s) {
    this.state.s = Math.max(0, Math.min(this.games.steps, s));
    this.slider.value = this.state.s;
    this.drawArena(); this.drawCursor(); this.showStats();
  }

  drawArena() {
    const ctx = this.arena.getContext("2d"), game = this.current, s = this.state.s, k = this.k;
    const { rear_scope_r: r, rear_scope_phi: phi, radius } = this.data.game;
    ctx.clearRect(0, 0, this.arena.width, this.arena.height);
    // Scale bar: the rear scope's radius.
    const [bx, by] = [16, this.arena.height - 16];
    ctx.strokeStyle = "#555"; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(bx, by); ctx.lineTo(bx + r * k, by); ctx.stroke();
    ctx.fillStyle = "#555"; ctx.font = "11px sans-serif"; ctx.fillText(`${fmt(r)} (rear scope r)`, bx, by - 5);
    const holds = holder(game, s - 1), inside = { a: s > 0 && flagA(game, s - 1), b: s > 0 && flagB(game, s - 1) };
    for (const [who, other] of [["a", "b"], ["b", "a"]]) {
      const t = game[who], colour = AGENT[who];
      // The whole path, faint, then the last TRAIL steps fading with age.
      ctx.globalAlpha = 0.08; ctx.strokeStyle = colour; ctx.lineWidth = 1; ctx.beginPath();
      for (let i = 0; i <= game.T; i++) { const [px, py] = this.toCanvas(t.x[i], t.y[i]); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); }
      ctx.stroke();
      ctx.lineWidth = 2;
      for (let i = Math.max(1, s - TRAIL); i <= s; i++) {
        ctx.globalAlpha = 0.9 * (1 - (s - i) / TRAIL);
        ctx.beginPath(); ctx.moveTo(...this.toCanvas(t.x[i - 1], t.y[i - 1])); ctx.lineTo(...this.toCanvas(t.x[i], t.y[i])); ctx.stroke();
      }
      // The rear scope about the agent's back (heading + pi), fuller while the partner is inside it.
      const [px, py] = this.toCanvas(t.x[s], t.y[s]), back = t.heading[s] + Math.PI;
      ctx.globalAlpha = inside[other] ? 0.35 : 0.12; ctx.fillStyle = colour;
      ctx.beginPath(); ctx.moveTo(px, py); ctx.arc(px, py, r * k, -(back + phi), -(back - phi)); ctx.closePath(); ctx.fill();
      ctx.globalAlpha = 0.5; ctx.lineWidth = 1; ctx.stroke();
    }
    ctx.globalAlpha = 1;
    // Where the turn changed hands so far.
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1;
    for (let t = 0; t < s; t++) if ((game.flags[t] >> 4) & 1) for (const who of ["a", "b"]) {
      const [px, py] = this.toCanvas(game[who].x[t + 1], game[who].y[t + 1]);
      ctx.beginPath(); ctx.arc(px, py, 3, 0, 2 * Math.PI); ctx.stroke();
    }
    ["a", "b"].forEach((who, i) => {
      const t = game[who], [px, py] = this.toCanvas(t.x[s], t.y[s]), size = Math.max(radius * k, 6), h = t.heading[s];
      if (holds === i) {  // the agent holding the turn: a golden halo
        ctx.fillStyle = "rgba(255, 190, 0, 0.55)"; ctx.beginPath(); ctx.arc(px, py, size + 7, 0, 2 * Math.PI); ctx.fill();
      }
      ctx.fillStyle = AGENT[who]; ctx.beginPath(); ctx.arc(px, py, size, 0, 2 * Math.PI); ctx.fill();
      ctx.strokeStyle = "#000"; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(px, py);
      ctx.lineTo(px + 2.2 * size * Math.cos(h), py - 2.2 * size * Math.sin(h)); ctx.stroke();
      ctx.fillStyle = "#000"; ctx.font = "bold 12px sans-serif"; ctx.fillText(who.toUpperCase(), px + size + 3, py - size - 2);
    });
  }

  // The strips (g_a, g_b, holder, prediction errors) of the whole game, drawn once per game; the cursor on top.
  drawStrips() {
    const c = document.createElement("canvas"); c.width = this.strips.width; c.height = this.strips.height;
    const ctx = c.getContext("2d"), game = this.current, T = game.T, left = this.stripLeft = 110, W = c.width - left - 8;
    const x = t => left + t / T * W;
    ctx.fillStyle = "#fcfcfc"; ctx.fillRect(0, 0, c.width, c.height);
    ctx.font = "11px sans-serif"; ctx.textBaseline = "middle";
    const rows = [["A has the turn (g_a)", t => flagA(game, t), AGENT.a], ["B has the turn (g_b)", t => flagB(game, t), AGENT.b],
                  ["holder", t => holder(game, t) >= 0, t => holder(game, t) ? AGENT.b : AGENT.a]];
    rows.forEach(([name, on, colour], i) => {
      const y = 6 + i * 18;
      ctx.fillStyle = "#333"; ctx.fillText(name, 4, y + 6);
      ctx.fillStyle = "#eee"; ctx.fillRect(left, y, W, 12);
      for (let t = 0; t < T; t++) if (on(t)) {
        ctx.fillStyle = typeof colour === "function" ? colour(t) : colour; ctx.fillRect(x(t), y, Math.max(W / T, 1), 12);
      }
    });
    const top = 6 + 3 * 18 + 4, height = (c.height - top - 14) / 2 - 4;
    const max = Math.max(...game.errorA, ...game.errorB, 1e-9);
    [["prediction error A", game.errorA, AGENT.a], ["prediction error B", game.errorB, AGENT.b]].forEach(([name, e, colour], i) => {
      const y0 = top + i * (height + 6);
      ctx.fillStyle = "#333"; ctx.fillText(name, 4, y0 + height / 2); ctx.fillStyle = "#888"; ctx.fillText(`0 – ${fmt(max)}`, 4, y0 + height / 2 + 12);
      ctx.fillStyle = "#f4f4f4"; ctx.fillRect(left, y0, W, height);
      ctx.strokeStyle = colour; ctx.lineWidth = 1; ctx.beginPath();
      e.forEach((v, t) => { const py = y0 + height - v / max * height; t ? ctx.lineTo(x(t + 0.5), py) : ctx.moveTo(x(t + 0.5), py); });
      ctx.stroke();
    });
    ctx.fillStyle = "#555"; ctx.textBaseline = "alphabetic"; ctx.textAlign = "center";
    for (const t of ticks(0, T, 10)) ctx.fillText(t, x(t), c.height - 2);
    this.stripImage = c;
  }

  drawCursor() {
    const ctx = this.strips.getContext("2d"), x = this.stripLeft + this.state.s / this.games.steps * (this.strips.width - this.stripLeft - 8);
    ctx.drawImage(this.stripImage, 0, 0);
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1.5; ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, this.strips.height - 12); ctx.stroke();
  }

  showStats() {
    const game = this.current, s = this.state.s, g = this.games.generations[this.state.index], st = game.stats;
    const who = ["nobody yet", "A", "B"][holder(game, s - 1) + 1];
    const rows = [
      ["generation", g + (this.data.labels[String(g)] ? ` (${this.data.labels[String(g)]})` : ""), "generation"],
      ["game", this.state.noisy ? `with noise ±${fmt(this.games.noise)} (seed ${this.games.noise_seed})` : "noise-free", "game"],
      ["turn performance", fmt(st.turnPerformance), "tp", st.turnPerformance],
      ["role switches", st.switches, "switches", st.switches],
      ["A's share of turn time", fmt(st.turnShareA), "share", st.turnShareA],
      ["mean prediction error A / B", `${fmt(st.meanErrorA)} / ${fmt(st.meanErrorB)}`, "error"],
      ["step", `${s} of ${game.T}`, "step", s],
      ["holder", who, "holder"],
      ["switches so far", game.switchesBefore[s], "switches-so-far", game.switchesBefore[s]],
    ];
    const box = document.getElementById("stats"); box.textContent = "";
    const t = el("table", {}, box);
    for (const [name, text, id, value] of rows) {
      const tr = el("tr", {}, t); el("td", {}, tr, name);
      const td = el("td", { id: `stat-${id}` }, tr, String(text));
      if (value !== undefined) td.dataset.value = String(value);  // full precision, for checks
    }
    el("p", { class: "hint" }, box, "Golden halo: the agent holding the turn (in its partner's rear scope for " +
       `${this.data.game.min_turn_hold} steps); wedges: rear scopes, fuller while the partner is inside; ` +
       "circles: where the turn changed hands. Keys: space, left, right.");
  }
}

// ---- the page ------------------------------------------------------------------------------------------------

startReport(
  (data, constant) => { const run = data.run, g = data.game;
    return `seed ${run.seed} · ${run.generations} generations archived · rear scope r ${fmt(g.rear_scope_r)}, ` +
      `half-angle ${fmt(g.rear_scope_phi)} rad · sensor noise ±${fmt(g.sensor_noise)} in evolution · ` + constant +
      `player: ${data.games.generations.length} generations' best pairs, ${data.games.steps} steps each`; },
  data => `No analysis in ${data.run.analysis} yet (tt-jax classify, noise, coupling ... write their JSON there).`,
  (data, onGeneration) => new Player(data, onGeneration));
