// A second host of the serial link, written from docs/protocol.md alone (no C++ read), in
// another language: it frames, numbers and parses every message as the spec says, and drives
// `planegrip emulator` through a handshake, setpoints, a move and its resend, a refused move,
// STOP, and the watchdog. Each step asserts what the spec promises; a difference between the
// spec and the C++ fails it. Run by ctest (SpecHost):
//   node tests/link/spec_host.mjs PLANEGRIP_BINARY SCENE.yaml WORK_DIR
// With SPEC_HOST_LINK=PATH it drives the controller already on PATH instead of starting the
// emulator (make hil-check: the firmware in QEMU).
import { spawn } from "node:child_process";
import fs from "node:fs";
import path from "node:path";

const [binary, scene, work] = process.argv.slice(2);
const given = process.env.SPEC_HOST_LINK || "";
if (!given) {
  fs.rmSync(work, { recursive: true, force: true });
  fs.mkdirSync(work, { recursive: true });
}
const pty = given || path.join(work, "robot");

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// --- Framing (spec: "Framing") ---------------------------------------------------------------
const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();
function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = CRC_TABLE[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
function cobsEncode(raw) {
  const out = [0];
  let codeAt = 0, code = 1;
  for (const b of raw) {
    if (b === 0) {
      out[codeAt] = code;
      codeAt = out.length;
      out.push(0);
      code = 1;
    } else {
      out.push(b);
      if (++code === 0xff) {
        out[codeAt] = code;
        codeAt = out.length;
        out.push(0);
        code = 1;
      }
    }
  }
  out[codeAt] = code;
  return out;
}
function cobsDecode(block) {
  const out = [];
  for (let i = 0; i < block.length;) {
    const code = block[i++];
    if (code === 0 || i + code - 1 > block.length) return null;
    for (let k = 1; k < code; k++) out.push(block[i++]);
    if (code < 0xff && i < block.length) out.push(0);
  }
  return out;
}
function frame(type, seq, body = []) {
  const raw = [type, seq, ...body];
  const crc = crc32(raw);
  raw.push(crc & 0xff, (crc >>> 8) & 0xff, (crc >>> 16) & 0xff, crc >>> 24);
  return Buffer.from([...cobsEncode(raw), 0]);
}
// Body lengths by type (spec: "Messages").
const LENGTH = { 0x81: 8, 0x82: 3, 0x90: 96 };

// --- Messages (spec: tables) -------------------------------------------------------------------
const le = {
  u16: (v) => [v & 0xff, (v >>> 8) & 0xff],
  i16: (v) => le.u16(v & 0xffff),
  i32: (v) => [v & 0xff, (v >>> 8) & 0xff, (v >>> 16) & 0xff, (v >>> 24) & 0xff],
};
function parseTelemetry(b) {
  const d = Buffer.from(b);
  const t = {
    time_ms: d.readUInt32LE(0), flags: d.readUInt16LE(4), setpoint_seq: d.readUInt8(6),
    move_done: d.readUInt8(7), x_um: d.readInt32LE(8), y_um: d.readInt32LE(12),
    yaw_urad: d.readInt32LE(16), position: [], effort: [], last_error: d.readUInt8(84),
    error_joint: d.readUInt8(85), error_count: d.readUInt16LE(86),
    watchdog_trips: d.readUInt32LE(88), frames_dropped: d.readUInt32LE(92),
  };
  for (let j = 0; j < 16; j++) {
    t.position.push(d.readInt16LE(20 + 2 * j));
    t.effort.push(d.readInt16LE(52 + 2 * j));
  }
  return t;
}
const ARMED = 1, TRIPPED = 2, STOPPED = 4, MOVING = 8;

// --- The link ----------------------------------------------------------------------------------
const emulator = given ? null : spawn(binary, ["emulator", "--scene", scene, "--pty", pty], {
  stdio: ["ignore", "pipe", "pipe"],
});
let emulatorLog = "";
emulator?.stdout.on("data", (d) => (emulatorLog += d));
emulator?.stderr.on("data", (d) => (emulatorLog += d));
for (let i = 0; i < 400 && !fs.existsSync(pty + ".camera"); i++) await sleep(50);
check(fs.existsSync(pty), "the emulator made its pseudo-terminal");

const fd = fs.openSync(pty, "r+");
const telemetry = [], acks = [], helloAcks = [];
let pending = [];
let reading = true;
(async () => {
  const buffer = Buffer.alloc(4096);
  while (reading) {
    let n = 0;
    try {
      n = await new Promise((resolve, reject) =>
        fs.read(fd, buffer, 0, buffer.length, null, (e, k) => (e ? reject(e) : resolve(k))));
    } catch (e) {
      if (e.code === "EAGAIN") { await sleep(2); continue; }
      break;
    }
    for (let i = 0; i < n; i++) {
      if (buffer[i] !== 0) { pending.push(buffer[i]); continue; }
      const raw = cobsDecode(pending);
      pending = [];
      if (!raw || raw.length < 6) continue;
      const body = raw.slice(2, raw.length - 4);
      const crc = raw[raw.length - 4] | (raw[raw.length - 3] << 8) | (raw[raw.length - 2] << 16) |
                  (raw[raw.length - 1] << 24);
      if (crc32(raw.slice(0, raw.length - 4)) !== crc >>> 0) continue;
      if (LENGTH[raw[0]] !== body.length) continue;
      const at = Date.now();
      if (raw[0] === 0x90) telemetry.push({ at, ...parseTelemetry(body) });
      if (raw[0] === 0x82) acks.push({ seq: body[0], type: body[1], result: body[2] });
      if (raw[0] === 0x81) {
        const d = Buffer.from(body);
        helloAcks.push({ version: d.readUInt16LE(0), joints: d[2], hello_seq: d[3],
                         watchdog_ms: d.readUInt32LE(4) });
      }
    }
  }
})();
const send = (buf) => fs.writeSync(fd, buf);
const last = () => telemetry[telemetry.length - 1];

// Spec: "The controller streams TELEMETRY every control cycle from power-up, before any HELLO".
await sleep(300);
check(telemetry.length >= 10, `telemetry before HELLO (${telemetry.length} frames in 300 ms)`);
check(telemetry.length > 0 && !(last().flags & ARMED), "the controller starts disarmed");

// Spec: two counters on the host: commands +1 for each new one, setpoints their own.
let commandSeq = 10, setpointSeq = 200;  // "each counter starts where its sender likes"
async function command(type, body = [], tries = 11) {
  const seq = commandSeq++ & 0xff;
  const seen = type === 0x01 ? helloAcks.length : acks.length;
  for (let k = 0; k < tries; k++) {
    send(frame(type, seq, body));
    await sleep(50);
    if (type === 0x01) {
      const a = helloAcks.slice(seen).find((h) => h.hello_seq === seq);
      if (a) return a;
    } else {
      const a = acks.slice(seen).find((x) => x.seq === seq && x.type === type);
      if (a) return a;
    }
  }
  return null;
}

const hello = await command(0x01, le.u16(2));
check(hello !== null, "HELLO answered by a HELLO_ACK that echoes its seq");
check(hello && hello.version === 2 && hello.joints === 16, "HELLO_ACK: version 2, 16 joints");
check(hello && hello.watchdog_ms === 200, `HELLO_ACK: the watchdog's 200 ms (${hello?.watchdog_ms})`);

const arm = await command(0x02);
check(arm && arm.result === 0, "ARM acknowledged ok");
await sleep(30);
check(last().flags & ARMED, "armed after ARM");

// Setpoints: the joints held where they are (no "hold" value: the measured angles sent back),
// 100 mm/s forward for 1 s at 100 Hz.
const hold = last().position.slice();
function setpoint(forward, yaw = 0) {
  const body = [];
  for (const q of hold) body.push(...le.i16(q));
  body.push(...le.i16(forward), ...le.i16(yaw));
  send(frame(0x10, setpointSeq++ & 0xff, body));
}
const x0 = last().x_um;
const driveEnd = Date.now() + 1000;
while (Date.now() < driveEnd) { setpoint(100); await sleep(10); }
for (let k = 0; k < 40; k++) { setpoint(0); await sleep(10); }  // and ramped down to rest
await sleep(50);  // the telemetry that followed the last setpoint (over QEMU's pty, later)
const driven = (last().x_um - x0) / 1000;
check(driven > 85 && driven < 115, `1 s at 100 mm/s drove ${driven.toFixed(1)} mm (ramped at 1 m/s^2)`);
check(last().setpoint_seq === ((setpointSeq - 1) & 0xff), "telemetry echoes the last setpoint's seq");
check(telemetry.slice(-50).every((t, i, a) => i === 0 || t.time_ms > a[i - 1].time_ms),
      "the controller's clock advances frame by frame");

// A MOVE: 100 mm at 200 mm/s, no turns; odometry advances through it, move_done says its end.
const move = [7, ...le.i32(0), ...le.i32(100000), ...le.i32(0), ...le.u16(200), ...le.u16(500)];
const beforeMove = last().x_um;
const moveSeq = commandSeq & 0xff;
const moved = await command(0x04, move);
check(moved && moved.result === 0, "MOVE acknowledged ok");
let midway = false;
const moveEnd = Date.now() + 2000;
while (Date.now() < moveEnd && !(last().move_done === 7 && !(last().flags & MOVING))) {
  const d = (last().x_um - beforeMove) / 1000;
  if (d > 10 && d < 90) midway = true;
  setpoint(0);
  await sleep(10);
}
check(last().move_done === 7 && !(last().flags & MOVING), "move_done = 7 once the move ended");
check(midway, "odometry reported the base part-way through the move");
const moveDist = (last().x_um - beforeMove) / 1000;
check(moveDist > 90 && moveDist < 110, `the move went ${moveDist.toFixed(1)} mm`);
// Its resend (same seq and type): acknowledged again, not acted on twice.
const acksBefore = acks.length, xBefore = last().x_um;
send(frame(0x04, moveSeq, move));
for (let k = 0; k < 30; k++) { setpoint(0); await sleep(10); }
check(acks.slice(acksBefore).some((a) => a.seq === moveSeq && a.type === 4 && a.result === 0),
      "a resent MOVE is acknowledged again");
check(Math.abs(last().x_um - xBefore) < 2000, "and not run twice");

// A MOVE beyond the limits (6 m, max_move_distance 5 m): out_of_range (3), not started.
const far = [8, ...le.i32(0), ...le.i32(6000000), ...le.i32(0), ...le.u16(200), ...le.u16(500)];
const refused = await command(0x04, far);
check(refused && refused.result === 3, `a 6 m MOVE refused out_of_range (${refused?.result})`);
await sleep(50);
check(!(last().flags & MOVING) && last().last_error === 6, "not started; last_error out_of_range (6)");

// A setpoint beyond max_forward (500 mm/s): clamped and reported speed_limit (5).
setpoint(32767);
await sleep(30);
check(last().last_error === 5, `a setpoint of 32767 mm/s reported speed_limit (${last().last_error})`);
for (let k = 0; k < 80; k++) { setpoint(0); await sleep(10); }

// STOP: latched, disarms; setpoints then ignored (not_armed).
const stop = await command(0x03);
check(stop && stop.result === 0, "STOP acknowledged ok");
await sleep(30);
check((last().flags & STOPPED) && !(last().flags & ARMED), "stopped and disarmed after STOP");
const xStopped = last().x_um;
for (let k = 0; k < 30; k++) { setpoint(200); await sleep(10); }
check(Math.abs(last().x_um - xStopped) < 1000 && last().last_error === 4,
      "setpoints while stopped move nothing (not_armed)");

// ARM again, then silence: the watchdog trips after 200 ms, latched until ARM.
const rearm = await command(0x02);
check(rearm && rearm.result === 0 && !(last().flags & STOPPED), "ARM clears the stop");
for (let k = 0; k < 10; k++) { setpoint(0); await sleep(10); }
const trips = last().watchdog_trips;
await sleep(400);
check(last().flags & TRIPPED && !(last().flags & ARMED), "silent 400 ms: the watchdog tripped");
check(last().watchdog_trips === trips + 1 && last().last_error === 3, "counted once, reported watchdog (3)");

// A new connection: HELLO from seq 0 again, ARM on seq 1 (the last host's numbers).
commandSeq = 0;
const again = await command(0x01, le.u16(2));
const rearmed = await command(0x02);
await sleep(30);
check(again && rearmed && rearmed.result === 0 && (last().flags & ARMED),
      "a second connection, numbered from 0 again, arms");
await command(0x03);

reading = false;
fs.closeSync(fd);
if (emulator) {
  emulator.kill("SIGTERM");
  await new Promise((r) => emulator.on("exit", r));
}
if (failures > 0) {
  console.log(`spec host: ${failures} checks failed\n--- emulator ---\n${emulatorLog}`);
  process.exit(1);
}
console.log("spec host: every check passed");
process.exit(0);
