// planegrip console: the page talks to planegrip serve with the token from its own URL.
"use strict";
const token = new URLSearchParams(location.search).get("token") || "";
const $ = (id) => document.getElementById(id);
let state = null;        // /api/state
let poses = [];          // {kind: "view"|"move", odometry, truth}
let result = null;       // the "done" event
let source = null;

function withToken(path) { return path + (path.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(token); }

async function api(method, path, body) {
  const response = await fetch(path, {
    method,
    headers: { "Authorization": "Bearer " + token, "Content-Type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  if (response.status === 401) refused();
  const json = await response.json().catch(() => ({}));
  return { status: response.status, json };
}

function refused() {
  $("refused").hidden = false;
  $("status").textContent = "access refused";
  $("status").className = "status refused";
}

function setStatus(status) {
  $("status").textContent = status;
  $("status").className = "status " + status;
  const running = status === "running";
  for (const id of ["back", "forward", "left", "right", "start"]) $(id).disabled = running || status === "stopped";
  $("abort").disabled = !running;
  $("reset").disabled = status !== "stopped";
}

async function refresh() {
  const { status, json } = await api("GET", "/api/state");
  if (status !== 200) return;
  state = json;
  $("scene").textContent = "scene " + json.scene;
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
  if (event.type === "phase") {
    const li = document.createElement("li");
    li.textContent = `${event.name}  ${event.ms.toFixed(2)} ms  ${event.note || ""}`;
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
  $("phases").innerHTML = "";
  $("estimate").textContent = "";
  $("terminal").textContent = "";
  $("terminal").dataset.state = "";
  $("files").innerHTML = "";
}

function listen() {
  if (source) source.close();
  source = new EventSource(withToken("/api/events"));
  source.addEventListener("reset", clearRun);
  source.onmessage = (m) => onEvent(JSON.parse(m.data));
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
  const pose = (p, colour, label) => {
    const [u, v] = px(p.x_m, p.y_m), a = -p.yaw_deg * Math.PI / 180;
    g.fillStyle = colour; g.beginPath(); g.arc(u, v, 5, 0, 2 * Math.PI); g.fill();
    g.strokeStyle = colour; g.beginPath(); g.moveTo(u, v); g.lineTo(u + 18 * Math.cos(a), v + 18 * Math.sin(a)); g.stroke();
    if (label) { g.fillStyle = "#222"; g.font = "12px sans-serif"; g.fillText(label, u + 7, v - 7); }
  };
  polygon(state.object_footprint, "#c3b", "rgba(204, 51, 187, 0.15)");
  if (result) for (const face of result.fused_faces || []) polygon(face, "#e80");
  pose(state.start, "#555", "start");
  for (const p of poses) {
    pose(p.truth, "#888");
    pose(p.odometry, "#27a", p.kind === "view" ? p.label || "" : "");
  }
  if (result && result.grip_pose) pose(result.grip_pose, "#2a7", "R");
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
  const { status, json } = await api("POST", "/api/start", {});
  $("message").textContent = status === 202 ? "" : json.error;
  refresh();
};
$("abort").onclick = async () => { await api("POST", "/api/abort", {}); };
$("estop").onclick = async () => { const { json } = await api("POST", "/api/estop", {}); $("message").textContent = "emergency stop: " + json.status; refresh(); };
$("reset").onclick = async () => { await api("POST", "/api/reset", {}); $("message").textContent = ""; refresh(); };

refresh().then(() => { if (!$("refused").hidden) return; listen(); });
setInterval(() => { if (state && state.status === "running") api("GET", "/api/state").then(({ json }) => { if (json.status) setStatus(json.status); }); }, 1000);
