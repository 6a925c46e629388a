// The lab view's page: one WebSocket brings frames (JSON, see src/web/frame.rs), a canvas
// draws the map from above, the panels show the numbers. Plain script, no libraries, so
// that the page works from the binary alone with no network.
"use strict";

const $ = (id) => document.getElementById(id);
const css = getComputedStyle(document.documentElement);
const color = (name) => css.getPropertyValue(name).trim();
const C = {
  truth: color("--truth"), belief: color("--belief"), link: color("--link"),
  ray: color("--ray"), range: color("--range"), odom: color("--odom"), grid: "#ece9e0",
};

// Stats the browser test and the frame-time measurement read.
const stats = { frames: 0, drawMs: [], lastSeq: 0 };
window.__view = { stats, last: null };

let socket = null;
let bounds = null; // [xmin, ymin, xmax, ymax], only grows, so the map does not jump
let runId = null; // the demo's run the page shows; a new one starts the page afresh
let lastCmd = null;

// The simulator node's seed parameter is a signed 64-bit integer.
const MAX_SEED = 9223372036854775807n;

function fmt(v, digits) {
  return v === null || v === undefined || !Number.isFinite(v) ? "–" : v.toFixed(digits);
}
function sig(v) {
  if (v === null || v === undefined || !Number.isFinite(v)) return "–";
  if (v === 0) return "0";
  const a = Math.abs(v);
  return a >= 1e4 || a < 1e-3 ? v.toExponential(2) : v.toPrecision(4);
}
function setValue(id, text, raw) {
  const el = $(id);
  el.textContent = text;
  if (raw === undefined || raw === null) el.removeAttribute("data-value");
  else el.dataset.value = String(raw);
}

// ------------------------------------------------------------------ connection
function connect() {
  socket = new WebSocket(`ws://${location.host}/ws`);
  socket.onopen = () => { $("link").textContent = "live"; $("link").className = "badge on"; };
  socket.onclose = () => {
    $("link").textContent = "disconnected · retrying";
    $("link").className = "badge off";
    setTimeout(connect, 1000);
  };
  socket.onmessage = (ev) => {
    let msg;
    try { msg = JSON.parse(ev.data); } catch (e) { return; }
    if (msg.error) {
      $("status").textContent = msg.error;
      if (lastCmd === "restart") seedMessage(msg.error, true);
      else $("source").textContent = msg.error;
      return;
    }
    if (msg.seq === undefined) return;
    render(msg);
  };
}
function send(cmd) {
  lastCmd = cmd.cmd;
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(cmd));
}
function seedMessage(text, bad) {
  $("seed-msg").textContent = text;
  $("seed-msg").className = bad ? "small bad" : "small muted";
}
// The seed is checked here for a quick answer, and again by the server; it travels as
// text, as a JavaScript number cannot hold every 64-bit integer.
function checkSeed(text) {
  const t = text.trim();
  const range = `a seed is a whole number from 0 to ${MAX_SEED}`;
  if (!t) return [null, `enter a seed: ${range}`];
  if (!/^[0-9]+$/.test(t)) return [null, `seed "${t}" is not a whole number: ${range}`];
  if (BigInt(t) > MAX_SEED) return [null, `seed ${t} is out of range: ${range}`];
  return [BigInt(t).toString(), null];
}
$("seed-box").onsubmit = (ev) => {
  ev.preventDefault();
  const [seed, err] = checkSeed($("seed").value);
  if (err) { seedMessage(err, true); return; }
  seedMessage(`restarting with seed ${seed}…`, false);
  send({ cmd: "restart", seed });
};
$("btn-play").onclick = () => send({ cmd: "play", speed: Number($("speed").value) });
$("speed").onchange = () => { if (window.__view.last?.controls?.playing) $("btn-play").click(); };
$("btn-pause").onclick = () => send({ cmd: "pause" });
$("btn-step").onclick = () => send({ cmd: "step" });
$("btn-resume").onclick = () => send({ cmd: "resume" });

// ------------------------------------------------------------------ panels
function render(f) {
  const t0 = performance.now();
  window.__view.last = f;
  stats.lastSeq = f.seq;
  const run = f.run ? f.run.id : null;
  if (run !== runId) {
    // Another run (a new seed): nothing of the previous one stays on the page.
    if (runId !== null) {
      bounds = null;
      stats.drawMs.length = 0;
      seedMessage(f.run ? `run ${f.run.id} with seed ${f.run.seed}, paused at t = 0` : "", false);
    }
    runId = run;
  }
  $("source").textContent = f.source;
  setValue("time", f.time_s === null ? "–" : `${fmt(f.time_s, 2)} s`, f.time_s);
  const k = f.step === null ? "–" : String(f.step);
  setValue("step", f.total_steps === null ? k : `${k} / ${f.total_steps}`, f.step);
  const e = f.evaluation;
  if (e) {
    setValue("pos-err", `${fmt(e.position_error_m, 3)} m`, e.position_error_m);
    setValue("head-err", `${fmt(e.heading_error_deg, 2)}°`, e.heading_error_deg);
    setValue("map-rms", e.landmarks_mapped ? `${fmt(e.map_rms_m, 3)} m RMS` : "no map yet",
      e.landmarks_mapped ? e.map_rms_m : null);
    setValue("mapped", `${e.landmarks_mapped} / ${e.landmarks_total}`, e.landmarks_mapped);
    setValue("eval-time", `t = ${fmt(e.stamp_s, 2)} s`, e.stamp_s);
    setValue("nees", fmt(e.pose_nees, 2), e.pose_nees);
  } else {
    for (const id of ["pos-err", "head-err", "map-rms", "mapped", "eval-time", "nees"]) setValue(id, "–");
    if (!f.truth) setValue("map-rms", "no evaluator");
  }
  const lastNis = f.nis.length ? f.nis[f.nis.length - 1] : null;
  setValue("nis", lastNis ? `${fmt(lastNis[1], 2)} / ${lastNis[2]}` : "–", lastNis ? lastNis[1] : null);
  // Controls: only with a simulator to drive.
  const c = f.controls;
  $("controls").hidden = !c.available;
  $("no-controls").hidden = c.available;
  // The seed: only where the view runs the simulator itself (the demo).
  $("seed-box").hidden = !(c.available && f.run);
  if (f.run) {
    $("run-id").textContent = String(f.run.id);
    $("run-seed").textContent = f.run.seed;
    $("seed").placeholder = f.run.seed;
  }
  $("status").textContent = c.status || "";
  $("btn-play").classList.toggle("active", c.playing !== null);
  $("btn-pause").classList.toggle("active", c.paused === true && c.playing === null);
  $("btn-resume").classList.toggle("active", c.paused === false);
  $("viewers").textContent = `${f.viewers} page${f.viewers === 1 ? "" : "s"} open`;
  drawMap(f);
  spark($("nees-spark"), f.nees.map(([t, v]) => [t, v]), 3, C.belief);
  spark($("nis-spark"), f.nis.map(([t, v, d]) => [t, v / d]), 1, C.ray);
  inspect(f.update);
  const ms = performance.now() - t0;
  stats.frames += 1;
  stats.drawMs.push(ms);
  if (stats.drawMs.length > 200) stats.drawMs.shift();
  const avg = stats.drawMs.reduce((a, b) => a + b, 0) / stats.drawMs.length;
  $("perf").textContent = `frame ${f.seq} drawn in ${ms.toFixed(1)} ms (mean ${avg.toFixed(1)} ms)`;
}

// ------------------------------------------------------------------ map
function growBounds(f) {
  const pts = [];
  const add = (x, y) => { if (Number.isFinite(x) && Number.isFinite(y)) pts.push([x, y]); };
  const r = f.sensor.max_range_m || 0;
  if (f.truth) {
    f.truth.landmarks.forEach((l) => add(l.x, l.y));
    f.truth.path.forEach(([x, y]) => add(x, y));
    if (f.truth.pose) { add(f.truth.pose[0] - r, f.truth.pose[1] - r); add(f.truth.pose[0] + r, f.truth.pose[1] + r); }
  }
  f.belief.landmarks.forEach((l) => add(l.x, l.y));
  f.belief.path.forEach(([x, y]) => add(x, y));
  if (f.belief.pose) { add(f.belief.pose[0] - r, f.belief.pose[1] - r); add(f.belief.pose[0] + r, f.belief.pose[1] + r); }
  if (!pts.length) return;
  let [x0, y0, x1, y1] = bounds || [pts[0][0], pts[0][1], pts[0][0], pts[0][1]];
  for (const [x, y] of pts) { x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y); }
  bounds = [x0, y0, x1, y1];
}

function drawMap(f) {
  const cv = $("map");
  const g = cv.getContext("2d");
  g.clearRect(0, 0, cv.width, cv.height);
  growBounds(f);
  if (!bounds) return;
  const pad = 1.0;
  const [x0, y0, x1, y1] = [bounds[0] - pad, bounds[1] - pad, bounds[2] + pad, bounds[3] + pad];
  const s = Math.min(cv.width / Math.max(x1 - x0, 1e-3), cv.height / Math.max(y1 - y0, 1e-3));
  const ox = (cv.width - s * (x1 - x0)) / 2, oy = (cv.height - s * (y1 - y0)) / 2;
  const X = (x) => ox + s * (x - x0);
  const Y = (y) => cv.height - (oy + s * (y - y0));
  grid(g, cv, x0, y0, x1, y1, X, Y, s);

  const line = (pts, col, width, dash) => {
    if (pts.length < 2) return;
    g.beginPath();
    g.strokeStyle = col; g.lineWidth = width; g.setLineDash(dash);
    pts.forEach(([x, y], i) => (i ? g.lineTo(X(x), Y(y)) : g.moveTo(X(x), Y(y))));
    g.stroke();
    g.setLineDash([]);
  };
  const ellipse = (x, y, e, col, dash) => {
    if (!e || !Number.isFinite(e.a)) return;
    g.beginPath();
    g.strokeStyle = col; g.lineWidth = 1.2; g.setLineDash(dash);
    // Canvas y points down: the angle flips sign.
    g.ellipse(X(x), Y(y), Math.max(e.a * s, 0.5), Math.max(e.b * s, 0.5), -e.angle, 0, 2 * Math.PI);
    g.stroke();
    g.setLineDash([]);
  };
  const robot = (p, col, solid) => {
    const [x, y, th] = p;
    const L = Math.max(0.35 * s, 9);
    const pts = [[L, 0], [-0.6 * L, 0.5 * L], [-0.6 * L, -0.5 * L]].map(([u, v]) => [
      X(x) + u * Math.cos(th) + v * Math.sin(th), Y(y) - (u * Math.sin(th) - v * Math.cos(th)),
    ]);
    g.beginPath();
    pts.forEach(([u, v], i) => (i ? g.lineTo(u, v) : g.moveTo(u, v)));
    g.closePath();
    g.lineWidth = 2;
    g.strokeStyle = col;
    if (solid) { g.fillStyle = col; g.globalAlpha = 0.85; g.fill(); g.globalAlpha = 1; }
    else { g.setLineDash([4, 3]); g.fillStyle = "#ffffff"; g.fill(); }
    g.stroke();
    g.setLineDash([]);
  };

  const truth = f.truth, b = f.belief;
  // Odometry alone, faint, for comparison.
  line(b.odometry_path, C.odom, 1, []);
  if (truth) line(truth.path, C.truth, 2, []);
  line(b.path, C.belief, 2, [7, 5]);

  // Sensing radius around the pose the rays start from.
  const origin = truth && truth.pose ? truth.pose : b.pose;
  if (origin && f.sensor.max_range_m > 0) {
    g.beginPath();
    g.strokeStyle = C.range; g.lineWidth = 1; g.setLineDash([3, 4]);
    g.arc(X(origin[0]), Y(origin[1]), f.sensor.max_range_m * s, 0, 2 * Math.PI);
    g.stroke(); g.setLineDash([]);
  }
  for (const r of f.sensor.rays) {
    g.beginPath();
    g.strokeStyle = C.ray; g.lineWidth = 1.5;
    g.moveTo(X(r.from[0]), Y(r.from[1])); g.lineTo(X(r.to[0]), Y(r.to[1]));
    g.stroke();
    g.beginPath(); g.fillStyle = C.ray; g.arc(X(r.to[0]), Y(r.to[1]), 3, 0, 2 * Math.PI); g.fill();
  }

  // Error links: truth to belief, per landmark ID and for the robot. Each kind of mark is
  // one path and one stroke or fill: a thousand landmarks stay one draw call each.
  const trueById = new Map();
  if (truth) truth.landmarks.forEach((l) => { if (l.id !== null) trueById.set(l.id, l); });
  g.strokeStyle = C.link; g.lineWidth = 1;
  g.beginPath();
  for (const l of b.landmarks) {
    const t = trueById.get(l.id);
    if (!t) continue;
    g.moveTo(X(t.x), Y(t.y)); g.lineTo(X(l.x), Y(l.y));
  }
  if (truth && truth.pose && b.pose) {
    g.moveTo(X(truth.pose[0]), Y(truth.pose[1])); g.lineTo(X(b.pose[0]), Y(b.pose[1]));
  }
  g.stroke();

  // Truth: solid; labels only while they stay readable.
  if (truth) {
    const rDot = truth.landmarks.length > 200 ? 2.5 : 6;
    g.fillStyle = C.truth;
    g.beginPath();
    for (const l of truth.landmarks) {
      g.moveTo(X(l.x) + rDot, Y(l.y));
      g.arc(X(l.x), Y(l.y), rDot, 0, 2 * Math.PI);
    }
    g.fill();
    if (truth.landmarks.length <= 100) {
      g.font = "12px system-ui, sans-serif";
      for (const l of truth.landmarks) if (l.id !== null) g.fillText(`L${l.id}`, X(l.x) + 8, Y(l.y) - 8);
    }
  }
  // Belief: dashed outlines and contours.
  g.strokeStyle = C.belief; g.lineWidth = 1.2; g.setLineDash([4, 3]);
  g.beginPath();
  for (const l of b.landmarks) {
    const e = l.ellipse;
    if (!e || !Number.isFinite(e.a)) continue;
    const ra = Math.max(e.a * s, 0.5);
    g.moveTo(X(l.x) + ra * Math.cos(-e.angle), Y(l.y) + ra * Math.sin(-e.angle));
    g.ellipse(X(l.x), Y(l.y), ra, Math.max(e.b * s, 0.5), -e.angle, 0, 2 * Math.PI);
  }
  g.stroke();
  const d = b.landmarks.length > 200 ? 3 : 6;
  g.lineWidth = 1.5; g.setLineDash([2, 2]);
  g.beginPath();
  for (const l of b.landmarks) {
    const px = X(l.x), py = Y(l.y);
    g.moveTo(px, py - d); g.lineTo(px + d, py); g.lineTo(px, py + d); g.lineTo(px - d, py); g.closePath();
  }
  g.stroke();
  g.setLineDash([]);
  if (truth && truth.pose) robot(truth.pose, C.truth, true);
  if (b.pose) {
    ellipse(b.pose[0], b.pose[1], b.ellipse, C.belief, [4, 3]);
    robot(b.pose, C.belief, false);
  }
}

function grid(g, cv, x0, y0, x1, y1, X, Y, s) {
  const span = Math.max(x1 - x0, y1 - y0);
  const stepM = span > 200 ? 50 : span > 60 ? 10 : span > 20 ? 5 : 1;
  g.strokeStyle = C.grid; g.lineWidth = 1;
  g.fillStyle = "#9ca3af"; g.font = "10px system-ui, sans-serif";
  for (let x = Math.ceil(x0 / stepM) * stepM; x <= x1; x += stepM) {
    g.beginPath(); g.moveTo(X(x), 0); g.lineTo(X(x), cv.height); g.stroke();
    g.fillText(`${x}`, X(x) + 2, cv.height - 3);
  }
  for (let y = Math.ceil(y0 / stepM) * stepM; y <= y1; y += stepM) {
    g.beginPath(); g.moveTo(0, Y(y)); g.lineTo(cv.width, Y(y)); g.stroke();
    g.fillText(`${y}`, 2, Y(y) - 2);
  }
  g.fillText(`grid ${stepM} m`, cv.width - 60, 12);
  void s;
}

// ------------------------------------------------------------------ sparklines
function spark(cv, pts, ref, col) {
  const g = cv.getContext("2d");
  g.clearRect(0, 0, cv.width, cv.height);
  const vals = pts.filter(([, v]) => Number.isFinite(v));
  if (!vals.length) return;
  const t0 = vals[0][0], t1 = Math.max(vals[vals.length - 1][0], t0 + 1e-9);
  const vmax = Math.max(ref * 3, ...vals.map(([, v]) => v));
  const X = (t) => 2 + ((cv.width - 4) * (t - t0)) / (t1 - t0);
  const Y = (v) => cv.height - 2 - ((cv.height - 4) * Math.min(v, vmax)) / vmax;
  g.strokeStyle = "#cbd5e1"; g.setLineDash([3, 3]); g.beginPath();
  g.moveTo(0, Y(ref)); g.lineTo(cv.width, Y(ref)); g.stroke(); g.setLineDash([]);
  g.strokeStyle = col; g.lineWidth = 1.3; g.beginPath();
  vals.forEach(([t, v], i) => (i ? g.lineTo(X(t), Y(v)) : g.moveTo(X(t), Y(v))));
  g.stroke();
}

// ------------------------------------------------------------------ inspection
function matrix(name, vals, rows, cols, rowNames, colNames) {
  if (!vals || vals.every((v) => v === null)) return "";
  let h = `<table><tr><th>${name}</th>${colNames.map((c) => `<th>${c}</th>`).join("")}</tr>`;
  for (let r = 0; r < rows; r++) {
    h += `<tr><th>${rowNames[r]}</th>`;
    for (let c = 0; c < cols; c++) h += `<td>${sig(vals[r * cols + c])}</td>`;
    h += "</tr>";
  }
  return h + "</table>";
}
const deg = (v) => (v === null ? null : (v * 180) / Math.PI);

function inspect(u) {
  const el = $("inspect");
  if (!u) { el.textContent = "No update yet."; $("upd-head").textContent = ""; return; }
  $("upd-head").textContent =
    `t = ${fmt(u.stamp_s, 2)} s · ${u.jacobians} · NIS ${u.nis_dof ? `${sig(u.nis)} / ${u.nis_dof} dof` : "–"}`;
  const rb = ["r (m)", "β (°)"];
  let h = "";
  for (const d of u.detections) {
    h += `<div class="det"><span class="tag ${d.outcome}">${d.outcome}</span> landmark ${d.id}`;
    if (d.reject_reason) h += ` · ${d.reject_reason}`;
    if (Number.isFinite(d.nis)) h += ` · NIS ${sig(d.nis)}`;
    h += "<table><tr><th></th><th>z</th><th>h(x)</th><th>ν = z − h</th></tr>";
    for (let i = 0; i < 2; i++) {
      const conv = i ? deg : (v) => v;
      h += `<tr><th>${rb[i]}</th><td>${sig(conv(d.measured[i]))}</td><td>${sig(conv(d.predicted[i]))}</td>` +
        `<td>${sig(conv(d.innovation[i]))}</td></tr>`;
    }
    h += "</table>";
    h += matrix("S", d.s, 2, 2, ["r", "β"], ["r", "β"]);
    h += matrix("H robot", d.h_robot, 2, 3, ["r", "β"], ["x", "y", "θ"]);
    h += matrix("H landmark", d.h_landmark, 2, 2, ["r", "β"], ["Lx", "Ly"]);
    h += matrix("K robot", d.gain_robot, 3, 2, ["x", "y", "θ"], ["r", "β"]);
    h += matrix("K landmark", d.gain_landmark, 2, 2, ["Lx", "Ly"], ["r", "β"]);
    h += matrix("new L", d.landmark_position, 1, 2, ["mean"], ["x", "y"]);
    h += matrix("P_LL", d.landmark_covariance, 2, 2, ["Lx", "Ly"], ["Lx", "Ly"]);
    h += "</div>";
  }
  el.classList.remove("muted");
  el.innerHTML = h || "The scan had no detections.";
}

connect();
