// engram-web's page: state from Server-Sent Events, the camera as JPEGs
// fetched one at a time (a slow browser skips frames, nothing queues), the
// memory as a mosaic of thumbnails, goals, modes, teleop with a deadman.
// window.engram holds figures for the tests (frames shown, latencies).
"use strict";
const $ = (id) => document.getElementById(id);
const engram = (window.engram = { framesShown: 0, lastSeq: 0, cameraLatencyMs: [], overrides: 0, stops: 0, events: 0, help: null });
let state = null;
let mosaicImg = null, mosaicVersion = -1;
const SCALE = 3;

async function post(path, body, raw) {
  const r = await fetch(path, raw ? { method: "POST", body } : { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  const text = await r.text();
  if (!r.ok) $("status").textContent = `${path}: ${r.status} ${text}`;
  return r;
}

// ---- camera: one fetch in flight at most, the next as soon as one is shown ----
let fetching = false, latestSeq = 0;
async function fetchFrame(seq) {
  latestSeq = Math.max(latestSeq, seq);
  if (fetching || seq === engram.lastSeq) return;
  fetching = true;
  try {
    const r = await fetch("/api/frame.jpg");
    if (r.ok) {
      const stamp = Number(r.headers.get("X-Frame-Stamp-Ns"));
      const shownSeq = Number(r.headers.get("X-Frame-Seq"));
      const url = URL.createObjectURL(await r.blob());
      const img = $("camera");
      await new Promise((ok) => { img.onload = ok; img.onerror = ok; img.src = url; });
      requestAnimationFrame(() => {
        const painted = performance.timeOrigin + performance.now();
        if (shownSeq === engram.lastSeq) {  // nothing newer yet
          URL.revokeObjectURL(url);
          fetching = false;
          setTimeout(() => fetchFrame(latestSeq + 1), 20);
          return;
        }
        if (stamp > 0) {
          engram.cameraLatencyMs.push(painted - stamp / 1e6);
          if (engram.cameraLatencyMs.length > 5000) engram.cameraLatencyMs.shift();
        }
        engram.framesShown++;
        engram.lastSeq = shownSeq;
        img.dataset.seq = String(shownSeq);
        $("camera-info").textContent = `frame ${shownSeq}`;
        URL.revokeObjectURL(url);
        fetching = false;
        // The camera runs faster than the event stream: ask again at once
        // (the server answers with its newest frame; older ones are skipped).
        setTimeout(() => fetchFrame(latestSeq + 1), 15);
      });
      return;
    }
  } catch (_) {
    /* the link is down: the event stream reports it */
  }
  fetching = false;
}

// ---- memory mosaic ----
function tileOf(node) {
  const m = state.mosaic;
  return { x: (node % m.cols) * m.thumb_w * SCALE, y: Math.floor(node / m.cols) * m.thumb_h * SCALE, w: m.thumb_w * SCALE, h: m.thumb_h * SCALE };
}
function drawMosaic() {
  const c = $("mosaic"), g = c.getContext("2d");
  if (!state || !state.mosaic || !state.mosaic.cols || !mosaicImg) return;
  const m = state.mosaic;
  c.width = m.cols * m.thumb_w * SCALE;
  c.height = m.rows * m.thumb_h * SCALE;
  g.imageSmoothingEnabled = false;
  g.drawImage(mosaicImg, 0, 0, c.width, c.height);
  const r = state.robot || {};
  const box = (node, color, width) => {
    if (node === undefined || node === null || node >= m.nodes) return;
    const t = tileOf(node);
    g.strokeStyle = color;
    g.lineWidth = width;
    g.strokeRect(t.x + 1, t.y + 1, t.w - 2, t.h - 2);
  };
  if (r.path && r.path.length > 1) {
    g.strokeStyle = "#ffd400";
    g.lineWidth = 2;
    g.beginPath();
    r.path.forEach((n, i) => { const t = tileOf(n); const x = t.x + t.w / 2, y = t.y + t.h / 2; i ? g.lineTo(x, y) : g.moveTo(x, y); });
    g.stroke();
  }
  (r.matches || []).slice(1, 4).forEach((mm) => box(mm.node, "#3d7bd9", 2));
  if (state.help && state.help.candidates) state.help.candidates.forEach((cn) => box(cn.node, "#b04dff", 3));
  box(r.goal_node, "#ff3b3b", 3);
  box(r.node, "#2bd96b", 3);
  $("mosaic-info").textContent = `${m.nodes} nodes, version ${m.version}`;
}
function loadMosaic(version) {
  if (version === mosaicVersion) return;
  mosaicVersion = version;
  const img = new Image();
  img.onload = () => { mosaicImg = img; drawMosaic(); };
  img.src = `/api/mosaic.png?v=${version}`;
}
$("mosaic").addEventListener("click", (e) => {
  if (!state || !state.mosaic || !state.mosaic.cols) return;
  const c = $("mosaic"), rect = c.getBoundingClientRect();
  const x = ((e.clientX - rect.left) / rect.width) * c.width, y = ((e.clientY - rect.top) / rect.height) * c.height;
  const m = state.mosaic;
  const node = Math.floor(y / (m.thumb_h * SCALE)) * m.cols + Math.floor(x / (m.thumb_w * SCALE));
  if (node < m.nodes) {
    post("/api/goal", { node });
    $("goal-info").textContent = `goal: node ${node}`;
  }
});

// ---- goals and modes ----
$("goal-here").onclick = () => post("/api/goal", { here: true }).then(() => ($("goal-info").textContent = "goal: here"));
$("goal-clear").onclick = () => post("/api/goal", { clear: true }).then(() => ($("goal-info").textContent = "no goal"));
$("goal-photo").onchange = async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  const r = await post("/api/goal/image", f, true);
  $("goal-info").textContent = r.ok ? `goal: the photo ${f.name}` : "the photo was refused";
};
document.querySelectorAll("[data-mode]").forEach((b) => (b.onclick = () => post("/api/mode", { mode: b.dataset.mode, learning: true })));

// ---- teleop: one override per press, repeated while held, a stop on release ----
let held = null, repeat = null;
function press(action, el) {
  if (held === action) return;
  release();
  held = action;
  if (el) el.classList.add("held");
  post("/api/override", { action });
  engram.overrides++;
  if (action !== "stop") repeat = setInterval(() => { post("/api/override", { action }); engram.overrides++; }, 400);
}
function release() {
  if (held === null) return;
  clearInterval(repeat);
  document.querySelectorAll(".held").forEach((b) => b.classList.remove("held"));
  const was = held;
  held = null;
  if (was !== "stop") { post("/api/override", { action: "stop" }); engram.stops++; }
}
document.querySelectorAll(".drive").forEach((b) => {
  b.addEventListener("pointerdown", () => press(b.dataset.action, b));
  b.addEventListener("pointerup", release);
  b.addEventListener("pointerleave", release);
});
const keys = { ArrowUp: "forward", ArrowDown: "back", ArrowLeft: "spin_left", ArrowRight: "spin_right", " ": "stop" };
window.addEventListener("keydown", (e) => { if (keys[e.key] && !e.repeat) { e.preventDefault(); press(keys[e.key]); } });
window.addEventListener("keyup", (e) => { if (keys[e.key] === held) release(); });
window.addEventListener("blur", release);
document.addEventListener("visibilitychange", () => { if (document.hidden) release(); });

// ---- help requests ----
let helpSeq = null, dismissed = null;
function beep() {
  try {
    const a = new AudioContext(), o = a.createOscillator();
    o.frequency.value = 880;
    o.connect(a.destination);
    o.start();
    o.stop(a.currentTime + 0.2);
  } catch (_) { /* no sound: the banner is enough */ }
}
function showHelp(h) {
  if (!h || h.seq === dismissed) { $("help").classList.add("hidden"); return; }
  $("help").classList.remove("hidden");
  $("help-reason").textContent = `The robot asks for help: ${h.reason.replace("_", " ")}`;
  const none = (n) => (n === 4294967295 ? "none" : n);
  $("help-text").textContent = `at node ${none(h.node)}, goal node ${none(h.goal)}, ${h.steps} steps taken of ${h.estimate}`;
  engram.help = h;
  if (h.seq !== helpSeq) {
    helpSeq = h.seq;
    beep();
    const box = $("help-candidates");
    box.innerHTML = "";
    // "Where am I?" (ambiguous): one tile per place, a click says "here".
    // "Which place?" (ambiguous_goal): each place with the views beside it
    // (turned left, the place, turned right), a click makes it the goal.
    const whichGoal = h.reason === "ambiguous_goal";
    (h.candidates || []).forEach((cn) => {
      const c = document.createElement("canvas");
      c.className = "candidate";
      c.dataset.node = cn.node;
      c.title = whichGoal ? `node ${cn.node} (${Math.round(cn.p * 100)}%): go there` : `node ${cn.node} (${Math.round(cn.p * 100)}%): I am here`;
      const tiles = whichGoal ? [cn.left, cn.node, cn.right] : [cn.node];
      if (mosaicImg && state.mosaic.cols) {
        const m = state.mosaic;
        c.width = m.thumb_w * 4 * tiles.length;
        c.height = m.thumb_h * 4;
        const g = c.getContext("2d");
        g.imageSmoothingEnabled = false;
        tiles.forEach((n, i) => {
          if (n === undefined || n === 4294967295 || n >= m.nodes) return;  // not known: left dark
          g.drawImage(mosaicImg, (n % m.cols) * m.thumb_w, Math.floor(n / m.cols) * m.thumb_h, m.thumb_w, m.thumb_h, i * m.thumb_w * 4, 0, m.thumb_w * 4, c.height);
        });
      }
      c.onclick = () =>
        post(whichGoal ? "/api/goal" : "/api/locate", { node: cn.node }).then(() => { dismissed = h.seq; showHelp(h); });
      box.appendChild(c);
    });
  }
}
$("help-dismiss").onclick = () => { if (engram.help) { dismissed = engram.help.seq; showHelp(engram.help); } };

// ---- health ----
function plot(id, values, color) {
  const c = $(id), g = c.getContext("2d");
  g.fillStyle = "#0d0f12";
  g.fillRect(0, 0, c.width, c.height);
  if (values.length < 2) return;
  const max = Math.max(1, ...values);
  g.strokeStyle = color;
  g.beginPath();
  values.forEach((v, i) => { const x = (i / (values.length - 1)) * c.width, y = c.height - (v / max) * (c.height - 4) - 2; i ? g.lineTo(x, y) : g.moveTo(x, y); });
  g.stroke();
  g.fillStyle = "#9aa";
  g.fillText(String(Math.round(max)), 2, 10);
}
function drawHealth() {
  const body = $("health").querySelector("tbody");
  body.innerHTML = "";
  for (const [name, h] of Object.entries(state.health || {})) {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td>${name}</td><td>${h.cycles}</td><td>${h.misses}</td><td>${h.exec_p99_us.toFixed(0)} µs</td><td>${h.wake_p99_us.toFixed(0)} µs</td>`;
    tr.title = h.status;
    body.appendChild(tr);
  }
  const act = (state.health || {}).actuator;
  if (act) $("e2e").textContent = `${(act.e2e_p99_us / 1000).toFixed(2)} ms (p50 ${(act.e2e_p50_us / 1000).toFixed(2)} ms)`;
  const hist = state.history || {};
  plot("plot-e2e", (hist.actuator || []).map((h) => h.e2e_p99_us), "#ffd400");
  const n = Math.max(0, ...Object.values(hist).map((v) => v.length));
  const misses = [];
  for (let i = 0; i < n; i++) misses.push(Object.values(hist).reduce((s, v) => s + (v[i] ? v[i].misses : 0), 0));
  plot("plot-misses", misses, "#ff6b6b");
}

function drawLog() {
  const ol = $("log");
  ol.innerHTML = "";
  (state.log || []).forEach((c) => {
    const li = document.createElement("li");
    li.textContent = `#${c.seq % 100000} ${c.action} (${c.source})${c.goal_reached ? " goal reached" : ""} at node ${c.node}`;
    ol.appendChild(li);
  });
}

// ---- the event stream ----
function connect() {
  const es = new EventSource("/api/events");
  es.onopen = () => { $("link").textContent = "live"; $("link").className = "pill ok"; };
  es.onerror = () => {
    $("link").textContent = "link lost";
    $("link").className = "pill bad";
    release();  // deadman: no link, no driving
  };
  es.onmessage = (e) => {
    state = JSON.parse(e.data);
    engram.events++;
    engram.state = state;
    const r = state.robot || {};
    $("mode").textContent = `mode ${r.mode || "?"}`;
    // The view's distance to its nearest node: what a known place stays
    // under (the scale for memory.goal_match_max).
    const near = typeof r.distance === "number" ? `, view at ${r.distance.toFixed(3)} from node ${r.percept_node}` : "";
    $("where").textContent = `node ${r.node ?? "?"}${r.goal_node != null ? ` → ${r.goal_node}` : ""}${r.action ? `, ${r.action} (${r.source})` : ""}${near}`;
    if (state.frame && state.frame.seq) fetchFrame(state.frame.seq);
    if (state.mosaic && state.mosaic.version !== undefined) loadMosaic(state.mosaic.version);
    drawMosaic();
    drawLog();
    drawHealth();
    showHelp(state.help);
  };
}
connect();
