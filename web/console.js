// planegrip console: the page talks to planegrip serve with the token from its own URL.
"use strict";
const token = new URLSearchParams(location.search).get("token") || "";
const $ = (id) => document.getElementById(id);
let state = null;        // /api/state
let poses = [];          // {kind: "view"|"move", odometry, truth}
let result = null;       // the "done" event
let run = -1, since = 0;  // the events polled so far: of which mission, how many
let missionStart = null; // when the page saw the mission start (its clock)
let lastPhase = "";
let lostSince = null;    // when the server stopped answering
// The control lock's id while this page holds it (kept over a reload of this tab only).
let control = sessionStorage.getItem("planegrip_control") || "";
let yours = false;       // the server says this page controls the robot
let linkBanner = false;  // the banner is saying the link is gone

function withToken(path) { return path + (path.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(token); }

// A request with the token in its header, given up after `timeout_ms` (a server that is gone
// or hung answers nothing): throws then, as on a network error.
async function api(method, path, body, timeout_ms = 3000) {
  const abort = new AbortController();
  const timer = setTimeout(() => abort.abort(), timeout_ms);
  let response;
  try {
    response = await fetch(path, {
      method,
      headers: { "Authorization": "Bearer " + token, "Content-Type": "application/json",
                 ...(control ? { "X-Planegrip-Control": control } : {}) },
      body: body === undefined ? undefined : JSON.stringify(body),
      signal: abort.signal,
    });
  } catch (e) {
    throw new Error(abort.signal.aborted ? "no answer in " + timeout_ms / 1000 + " s" : "no connection");
  } finally {
    clearTimeout(timer);
  }
  if (response.status === 401) refused();
  const json = await response.json().catch(() => ({}));
  return { status: response.status, json };
}

function refused() {
  $("refused").hidden = false;
  $("status").textContent = "access refused";
  $("status").className = "status refused";
}

const clock = (t) => new Date(t).toTimeString().slice(0, 8);

// The banner: the server or the link gone, an E-STOP that did not get through. An E-STOP's
// failure stays until an E-STOP gets through.
function banner(text, kind = "") {
  const b = $("banner");
  const estop = kind === "estop-failed" || kind === "estop-ok";
  if (b.classList.contains("estop-failed") && !estop) return;
  b.hidden = !text;
  b.textContent = text;
  b.className = "banner " + kind;
}
function lost(why) {
  if (lostSince === null) lostSince = Date.now();
  $("status").textContent = "disconnected";
  $("status").className = "status disconnected";
  banner(`The console's server is not answering since ${clock(lostSince)} (${why}): what the ` +
         "robot does is unknown here, and an E-STOP from this page may not reach it.");
}
function connected() {
  if (lostSince === null) return;
  lostSince = null;
  banner("");
}

function setStatus(status) {
  $("status").textContent = status;
  const failed = status === "finished" && result && result.state !== "carried";
  $("status").className = "status " + status + (failed ? " failed" : "");
  const running = status === "running";
  // Only the page in control commands; E-STOP is every page's.
  for (const id of ["back", "forward", "left", "right", "start"]) $(id).disabled = !yours || running || status === "stopped";
  $("abort").disabled = !yours || !running;
  $("reset").disabled = !yours || status !== "stopped";
}

// Who controls the robot, from the state: this page, another (by name), or nobody.
function showControl(c) {
  yours = !!(c && c.yours);
  if (!yours && control) { control = ""; sessionStorage.removeItem("planegrip_control"); }
  $("control").textContent = yours ? `you control the robot (since ${c.since})`
    : c && c.held ? `watching: ${c.by} controls the robot (since ${c.since})`
    : "nobody controls the robot: take control to drive or start";
  $("control").className = yours ? "yours" : c && c.held ? "other" : "";
  $("take").textContent = c && c.held && !yours ? "Take over" : "Take control";
  $("take").hidden = yours;
  $("operator").hidden = yours;
  $("release").hidden = !yours;
}

// The robot panel: the link's health, the pose, the arms' joints; how old the news is.
function showRobot(r, overLink) {
  if (!r || !r.pose) {
    $("robot-age").textContent = "(no mission yet)";
    $("link").textContent = overLink ? "link: connects for each mission, drive and preview" : "simulator";
    return;
  }
  $("robot-age").textContent = r.age_s > 1 ? `(as of ${r.age_s.toFixed(0)} s ago)` : "(live)";
  const l = r.link;
  if (l) {
    const bad = l.lost || l.stopped || l.watchdog_tripped || (r.link_connected && l.telemetry_age_ms > 200);
    $("link").textContent = (r.link_connected ? "link: connected" : "link: not connected") +
      `, telemetry ${l.telemetry_age_ms.toFixed(0)} ms old, ${l.telemetry_received} received, ` +
      `${l.frames_dropped} lost here and ${l.controller_frames_dropped} at the controller, ` +
      `${l.commands_retried} resends, watchdog trips ${l.watchdog_trips}` +
      (l.stopped ? ", STOPPED" : "") + (l.lost ? ", LOST" : "") + (l.armed ? ", armed" : ", disarmed");
    $("link").className = "link" + (bad ? " bad" : "");
    // The link gone during a mission: a banner (the page's 1 s state poll shows it in 2 s).
    const silent = r.link_connected && l.telemetry_age_ms > 500;
    if (l.lost || silent) {  // a lost link stays said until the next mission
      banner(`The link to the robot is ${l.lost ? "LOST" : "silent for " + l.telemetry_age_ms.toFixed(0) + " ms"}` +
             ": its controller's watchdog stops it, and the mission ends link_lost.", "link");
      linkBanner = true;
    } else if (linkBanner) {
      linkBanner = false;
      banner("");
    }
  } else {
    $("link").textContent = "simulator";
    $("link").className = "link";
  }
  const p = r.pose;
  $("pose").textContent = `pose (odometry): x ${p.x_m.toFixed(3)} m, y ${p.y_m.toFixed(3)} m, ` +
                          `heading ${p.yaw_deg.toFixed(1)} deg`;
  const body = $("joints").tBodies[0];
  body.innerHTML = "";
  r.arms.names.forEach((name, i) => {
    const tr = body.insertRow();
    tr.insertCell().textContent = name;
    tr.insertCell().textContent = r.arms.position_deg[i].toFixed(1) + " deg";
    const e = r.arms.effort_nm[i];
    const cell = tr.insertCell();
    cell.textContent = e.toFixed(2) + " N m";
    if (Math.abs(e) > 18) cell.className = "high";  // the URDF's limit is 20
  });
}

async function refresh() {
  let answer;
  try { answer = await api("GET", "/api/state"); } catch (e) { lost(e.message); return; }
  const { status, json } = answer;
  if (status !== 200) return;
  connected();
  state = json;
  $("scene").textContent = "scene " + json.scene;
  showControl(json.control);
  showRobot(json.robot, json.over_link);
  setStatus(json.status);
  // Before a mission (or after a drive), the camera's view from where the robot stands;
  // after one, its last view stays.
  if (json.status !== "running" && poses.length === 0) showPreview();
  draw();
}

function showPreview() {
  $("camera").src = withToken("/api/preview.png") + "&t=" + Date.now();
  $("camera").dataset.view = "";
}

function onEvent(event) {
  if (missionStart === null) missionStart = Date.now();
  if (event.type === "phase") {
    const li = document.createElement("li");
    // When it ended (this page's clock), and the computation it took when it took any.
    const ms = event.ms > 0.005 ? `  ${event.ms.toFixed(2)} ms` : "";
    li.textContent = `${clock(Date.now())}  ${event.name}${ms}  ${event.note || ""}`;
    lastPhase = event.name;
    li.dataset.phase = event.name;
    $("phases").appendChild(li);
    // "observe X" ends the view just shown: X names it on the map (O, P, Q, G1...).
    if (event.name.startsWith("observe ")) {
      const view = [...poses].reverse().find((p) => p.kind === "view");
      if (view) view.label = event.name.slice("observe ".length);
    }
  } else if (event.type === "view") {
    $("camera").src = withToken(`/api/views/${event.index}.png`);
    $("camera").dataset.view = event.index;
    poses.push({ kind: "view", ...event });
  } else if (event.type === "move") {
    poses.push({ kind: "move", ...event });
  } else if (event.type === "done") {
    result = event;
    const e = event.estimate || {};
    if (e.width_m) $("estimate").textContent = `object estimate: W ${(1e3 * e.width_m).toFixed(1)} mm, H ${(1e3 * e.height_m).toFixed(1)} mm`;
    $("terminal").textContent = `${event.state}: ${event.message || ""}` + (event.arms_stowed ? " (arms stowed)" : "");
    $("terminal").dataset.state = event.state;
    $("terminal").className = event.state === "carried" ? "carried" : "failed";
    $("files").innerHTML = "";
    for (const name of event.files || []) {
      const li = document.createElement("li");
      const a = document.createElement("a");
      a.href = withToken("/api/files/" + name);
      a.download = name;
      a.textContent = name;
      li.appendChild(a);
      $("files").appendChild(li);
    }
    refresh();
  }
  draw();
}

function clearRun() {
  poses = [];
  result = null;
  missionStart = null;
  lastPhase = "";
  $("phases").innerHTML = "";
  $("estimate").textContent = "";
  $("terminal").textContent = "";
  $("terminal").dataset.state = "";
  $("files").innerHTML = "";
}

// The mission's events, polled (a stream would hold one of the browser's six connections to
// the host for as long as the page is open: six tabs, and the seventh could not even E-STOP).
// The poll is also the page's heartbeat: a server that does not answer shows in 1.5 s.
async function poll() {
  try {
    const { status, json } = await api("GET", `/api/events?poll=1&run=${run}&since=${since}`,
                                       undefined, 1500);
    if (status === 200) {
      connected();
      if (json.reset) { clearRun(); since = 0; }
      run = json.run;
      for (const event of json.events) onEvent(event);
      since += json.events.length;
    }
  } catch (e) {
    lost(e.message);
  }
  setTimeout(poll, 400);
}

// The current phase and how long the mission has run, in the header.
function showPhase() {
  const running = state && state.status === "running";
  if (!running || missionStart === null) {
    $("phase").textContent = running ? "starting" : "";
    return;
  }
  const s = Math.round((Date.now() - missionStart) / 1000);
  $("phase").textContent = `${Math.floor(s / 60)}:${String(s % 60).padStart(2, "0")} ` +
                           (lastPhase ? "after " + lastPhase : "starting");
}

// The top view: the object's true footprint, each pose (believed and true), fused faces and
// the grip pose, fitted to the canvas.
function draw() {
  const canvas = $("top"), g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  if (!state) return;
  const points = [...state.object_footprint, [state.start.x_m, state.start.y_m]];
  for (const p of poses) points.push([p.truth.x_m, p.truth.y_m], [p.odometry.x_m, p.odometry.y_m]);
  if (result && result.grip_pose) points.push([result.grip_pose.x_m, result.grip_pose.y_m]);
  if (result && result.carry_end) points.push([result.carry_end.x_m, result.carry_end.y_m]);
  let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const [x, y] of points) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
  const margin = 0.35, scale = Math.min(canvas.width / (x1 - x0 + 2 * margin), canvas.height / (y1 - y0 + 2 * margin));
  // World X to the right... the paper's figures have X up; here X right, Y up.
  const px = (x, y) => [(x - x0 + margin) * scale, canvas.height - (y - y0 + margin) * scale];
  const polygon = (outline, colour, fill) => {
    g.beginPath();
    outline.forEach(([x, y], i) => { const [u, v] = px(x, y); i ? g.lineTo(u, v) : g.moveTo(u, v); });
    g.closePath();
    if (fill) { g.fillStyle = fill; g.fill(); }
    g.strokeStyle = colour; g.lineWidth = 2; g.stroke();
  };
  // Labels go where no earlier label is (tried around the point in turn).
  const placed = [];
  const label = (text, u, v) => {
    g.font = "12px sans-serif";
    const w = g.measureText(text).width + 2, h = 13;
    const spots = [[7, -7], [7, 16], [-w - 7, -7], [-w - 7, 16], [7, -20], [-w - 7, 29]];
    let [x, y] = [u + 7, v - 7];
    for (const [du, dv] of spots) {
      const [cx, cy] = [u + du, v + dv];
      if (!placed.some((b) => cx < b[0] + b[2] && cx + w > b[0] && cy - h < b[1] && cy > b[1] - b[3])) {
        [x, y] = [cx, cy];
        break;
      }
    }
    placed.push([x, y, w, h]);
    g.fillStyle = "#222";
    g.fillText(text, x, y);
  };
  const pose = (p, colour, text) => {
    const [u, v] = px(p.x_m, p.y_m), a = -p.yaw_deg * Math.PI / 180;
    g.fillStyle = colour; g.beginPath(); g.arc(u, v, 5, 0, 2 * Math.PI); g.fill();
    g.strokeStyle = colour; g.beginPath(); g.moveTo(u, v); g.lineTo(u + 18 * Math.cos(a), v + 18 * Math.sin(a)); g.stroke();
    if (text) label(text, u, v);
  };
  // A scale bar: the round length nearest a fifth of the canvas.
  {
    const metres = [0.1, 0.2, 0.25, 0.5, 1, 2, 5].reduce((best, m) =>
      Math.abs(m * scale - canvas.width / 5) < Math.abs(best * scale - canvas.width / 5) ? m : best);
    const [u, v] = [12, canvas.height - 12];
    g.strokeStyle = "#222"; g.lineWidth = 2;
    g.beginPath(); g.moveTo(u, v - 4); g.lineTo(u, v); g.lineTo(u + metres * scale, v); g.lineTo(u + metres * scale, v - 4); g.stroke();
    g.fillStyle = "#222"; g.font = "12px sans-serif";
    g.fillText(metres >= 1 ? `${metres} m` : `${Math.round(metres * 100)} cm`, u + 4, v - 6);
  }
  polygon(state.object_footprint, "#c3b", "rgba(204, 51, 187, 0.15)");
  if (result) for (const face of result.fused_faces || []) polygon(face, "#e80");
  pose(state.start, "#555", "start");
  for (const p of poses) {
    pose(p.truth, "#888");
    pose(p.odometry, "#27a", p.kind === "view" ? p.label || "" : "");
  }
  if (result && result.grip_pose) pose(result.grip_pose, "#2a7", "R");
  if (result && result.grip_pose && result.carry_end && result.state === "carried") {
    const [a, b] = [px(result.grip_pose.x_m, result.grip_pose.y_m), px(result.carry_end.x_m, result.carry_end.y_m)];
    g.strokeStyle = "#2a7"; g.setLineDash([6, 4]); g.beginPath(); g.moveTo(...a); g.lineTo(...b); g.stroke(); g.setLineDash([]);
    pose(result.carry_end, "#2a7", "carried to");
  }
}

for (const button of document.querySelectorAll("[data-drive]")) {
  button.onclick = async () => {
    const { status, json } = await api("POST", "/api/drive", JSON.parse(button.dataset.drive));
    $("message").textContent = status === 200 ? "" : json.error;
    if (status === 200) { clearRun(); showPreview(); }
    refresh();
  };
}
$("start").onclick = async () => {
  if (!confirm("Start the mission? The robot will move, grip and carry on its own.")) return;
  const { status, json } = await api("POST", "/api/start", {});
  $("message").textContent = status === 202 ? "" : json.error;
  refresh();
};
$("abort").onclick = async () => { await api("POST", "/api/abort", {}); };
// E-STOP: says loudly when it did not get through (no answer in 2 s, or refused).
async function estop() {
  try {
    const { status, json } = await api("POST", "/api/estop", {}, 2000);
    if (status !== 200) throw new Error(json.error || "answered " + status);
    $("message").textContent = "emergency stop: " + json.status;
    banner("", "estop-ok");
  } catch (e) {
    banner(`EMERGENCY STOP DID NOT GET THROUGH (${e.message}) at ${clock(Date.now())}: stop the ` +
           "robot by its own switch.", "estop-failed");
  }
  refresh();
}
$("estop").onclick = estop;
// Space is E-STOP, anywhere on the page (its key-up would otherwise click a focused button).
document.addEventListener("keydown", (e) => {
  if (e.code !== "Space") return;
  e.preventDefault();
  if (!e.repeat) estop();
});
document.addEventListener("keyup", (e) => { if (e.code === "Space") e.preventDefault(); });
$("take").onclick = async () => {
  const over = $("take").textContent === "Take over";
  if (over && !confirm("Another operator controls the robot. Take control from them?")) return;
  const { status, json } = await api("POST", "/api/control",
                                     { take: true, name: $("operator").value || "operator", force: over });
  if (status === 200) {
    control = json.control.id;
    sessionStorage.setItem("planegrip_control", control);
  }
  $("message").textContent = status === 200 ? "" : json.error;
  refresh();
};
$("release").onclick = async () => {
  await api("POST", "/api/control", { release: true });
  control = "";
  sessionStorage.removeItem("planegrip_control");
  refresh();
};
$("reset").onclick = async () => { await api("POST", "/api/reset", {}); $("message").textContent = ""; refresh(); };

refresh().then(() => { if (!$("refused").hidden) return; poll(); });
// The status each second (the preview is not reloaded: over the link it takes the robot).
setInterval(async () => {
  try {
    const { json } = await api("GET", "/api/state", undefined, 1500);
    if (json.status) {
      state = json;
      showControl(json.control);
      showRobot(json.robot, json.over_link);
      setStatus(json.status);
      connected();
    }
  } catch (e) { lost(e.message); }
  showPhase();
}, 1000);
// The camera while idle, every second while this page is shown (the simulator renders it; over
// the link it is the camera alone, the controller not connected).
setInterval(() => {
  if (document.hidden || !state || state.status === "running" || poses.length > 0) return;
  showPreview();
}, 1000);
