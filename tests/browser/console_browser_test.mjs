// The operator's console in a real browser (Debian's chromium, headless, driven by
// puppeteer-core): run by scripts/browser-test.sh from the test command.
//   node console_browser_test.mjs PLANEGRIP SCENE OUT_DIR
// Without the token the page says access is refused; with it, a mission on the paper scene is
// started (after a confirmation) and watched to `carried` (phases and views shown; E-STOP, the
// status and the phase visible without scrolling on a laptop's 1280 x 720 and a phone's
// 390 x 844, each screenshot saved), a second one is aborted half-way, ending `aborted` with
// the arms stowed; from each of ten tabs at once E-STOP gets through; and with the server
// killed mid-mission the page says so within 2 s, and that an E-STOP did not get through.
import { spawn } from "node:child_process";
import { existsSync, mkdirSync, writeFileSync } from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";

const require = createRequire(process.env.PUPPETEER_DIR + "/");
const puppeteer = require("puppeteer-core");
const [planegrip, scene, out] = process.argv.slice(2);
mkdirSync(out, { recursive: true });
const token = "browser-test-token-0123456789";
writeFileSync(path.join(out, "token"), token + "\n");

const fail = (message) => { console.error("browser test: FAILED: " + message); process.exitCode = 1; };
const step = (what) => console.log("browser test: " + what);
const server = spawn(planegrip, ["serve", "--scene", scene, "--bind", "127.0.0.1:0", "--pace", "4",
  "--token-file", path.join(out, "token"), "--out", path.join(out, "runs")]);
const url = await new Promise((resolve, reject) => {
  let text = "";
  server.stdout.on("data", (d) => {
    text += d;
    const m = text.match(/http:\/\/127\.0\.0\.1:\d+\/\?token=\S+/);
    if (m) resolve(m[0]);
  });
  server.on("exit", (code) => reject(new Error("planegrip serve exited " + code)));
  setTimeout(() => reject(new Error("planegrip serve printed no URL in 30 s")), 30000);
});
const base = url.split("?")[0].replace(/\/$/, "");  // no trailing slash: base + "/x"
const browser = await puppeteer.launch({
  executablePath: "/usr/bin/chromium",
  headless: "new",
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic",
    "--no-first-run", "--disable-background-networking", "--disable-component-update",
    "--disable-sync"],
  userDataDir: path.join(out, "chromium-profile"),
});
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1200, height: 900 });
  page.on("pageerror", (e) => fail("the page threw: " + e.message));
  let confirmed = 0;
  page.on("dialog", (d) => { confirmed++; d.accept(); });
  // Whether these elements are wholly inside the viewport, the page not scrolled.
  const visible = (ids) => page.evaluate((ids) => ids.filter((id) => {
    const r = document.getElementById(id).getBoundingClientRect();
    return !(r.width > 0 && r.height > 0 && r.top >= 0 && r.left >= 0 &&
             r.bottom <= window.innerHeight && r.right <= window.innerWidth);
  }), ids);

  // Without the token: refused, and the page says so.
  const refused = await page.goto(base + "/");
  if (refused.status() !== 401) fail("without the token the page answered " + refused.status());
  if (!(await page.content()).includes("Access refused")) fail("the refused page does not say so");
  const wrong = await page.goto(base + "/?token=wrong-token-012345678901");
  if (wrong.status() !== 401) fail("a wrong token got " + wrong.status());

  step("a mission to carried");
  // With it: start, watch to the end.
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById("status").textContent === "idle", { timeout: 20000 });
  // Nobody controls: nothing but E-STOP may be pressed until this page takes control.
  if (!(await page.evaluate(() => document.getElementById("start").disabled))) {
    fail("start was enabled before the page took control");
  }
  await page.evaluate(() => { document.getElementById("operator").value = "laptop"; });
  await page.click("#take");
  await page.waitForFunction(() => document.getElementById("control").textContent.startsWith("you control") &&
    !document.getElementById("start").disabled, { timeout: 5000 });
  await page.click("#start");
  await page.waitForFunction(() => document.getElementById("status").textContent === "running", { timeout: 20000 });
  if (confirmed !== 1) fail("no confirmation was asked before the start");
  await page.waitForFunction(() => document.getElementById("phase").textContent.includes("after"), { timeout: 60000 });
  // The robot panel: the arms' eight joints and the pose, as the mission runs.
  await page.waitForFunction(() => document.querySelectorAll("#joints tbody tr").length === 8 &&
    document.getElementById("pose").textContent.startsWith("pose"), { timeout: 10000 })
    .catch(() => fail("the robot panel showed no joints or pose during the mission"));
  for (const [width, height, name] of [[1280, 720, "console-1280x720.png"], [390, 844, "console-390x844.png"]]) {
    await page.setViewport({ width, height });
    await page.evaluate(() => window.scrollTo(0, 0));
    const hidden = await visible(["estop", "status", "phase"]);
    if (hidden.length) fail(`at ${width} x ${height} not visible without scrolling: ${hidden}`);
    const box = await page.evaluate(() => document.getElementById("estop").getBoundingClientRect().height);
    if (box < 44) fail(`at ${width} x ${height} E-STOP is ${box} px high (a finger needs 44)`);
    await page.screenshot({ path: path.join(out, name) });
  }
  await page.setViewport({ width: 1200, height: 900 });
  await page.waitForFunction(() => document.getElementById("terminal").dataset.state, { timeout: 180000 });
  const ended = await page.evaluate(() => ({
    state: document.getElementById("terminal").dataset.state,
    text: document.getElementById("terminal").textContent,
    phases: [...document.querySelectorAll("#phases li")].map((li) => li.dataset.phase),
    view: document.getElementById("camera").dataset.view,
    camera: document.getElementById("camera").naturalWidth,
    estimate: document.getElementById("estimate").textContent,
    files: [...document.querySelectorAll("#files a")].map((a) => a.textContent),
  }));
  if (ended.state !== "carried") fail("the mission ended " + ended.state + ": " + ended.text);
  for (const phase of ["observe O", "observe P", "observe Q", "plan grip", "grip, lift, carry"]) {
    if (!ended.phases.includes(phase)) fail("phase '" + phase + "' not shown: " + ended.phases);
  }
  if (!ended.estimate.includes("W ")) fail("no object estimate shown");
  if (!ended.files.includes("report.json")) fail("report.json not offered: " + ended.files);
  const report = await page.evaluate(async (t) =>
    (await fetch("/api/files/report.json", { headers: { Authorization: "Bearer " + t } })).json(), token);
  if (report.terminal_state !== "carried") fail("report.json says " + report.terminal_state);
  // The last view shown is the mission's last (O, P, Q and the pre-grip views).
  if (ended.view !== String(report.views.length - 1) || !(ended.camera > 0)) {
    fail("the last view's overlay was not shown: view " + ended.view + " of " + report.views.length);
  }
  if (report.views.length < 4 || report.views[3].name !== "G1") fail("no pre-grip view G1 in report.json");
  if (!ended.phases.includes("observe G1")) fail("phase 'observe G1' not shown: " + ended.phases);
  await page.screenshot({ path: path.join(out, "console.png") });

  step("a mission aborted");
  // A second mission, aborted half-way.
  // Until the server's reset event reaches the page, it still shows the first mission (its
  // phases and `carried`): wait for that to clear, then for two of the new mission's phases.
  await page.click("#start");
  await page.waitForFunction(() => !document.getElementById("terminal").dataset.state &&
    document.querySelectorAll("#phases li").length >= 2, { timeout: 60000 });
  await page.click("#abort");
  await page.waitForFunction(() => document.getElementById("terminal").dataset.state, { timeout: 60000 });
  const aborted = await page.evaluate(() => document.getElementById("terminal").textContent);
  if (!aborted.startsWith("aborted") || !aborted.includes("arms stowed")) fail("the abort ended: " + aborted);

  step("ten tabs");
  // Ten tabs of the page at once: E-STOP from each gets through (a page that held a stream
  // per tab took all six of the browser's connections to the host).
  const tabs = [];
  for (let k = 0; k < 10; k++) {
    const tab = await browser.newPage();
    tab.on("pageerror", (e) => fail(`tab ${k} threw: ` + e.message));
    await tab.goto(url);
    tabs.push(tab);
  }
  // The first tab controls the robot; every other one watches, and says who controls.
  {
    await tabs[1].bringToFront();
    await tabs[1].waitForFunction(() => document.getElementById("control").textContent.includes("laptop controls"), { timeout: 5000, polling: 100 })
      .catch(() => fail("a second tab did not say that the laptop controls the robot"));
    const locked = await tabs[1].evaluate(() => ["start", "forward", "reset"].filter((id) => !document.getElementById(id).disabled));
    if (locked.length) fail("a watching tab could press " + locked);
    const refused = await tabs[1].evaluate(async (t) => (await fetch("/api/start", { method: "POST", body: "{}",
      headers: { Authorization: "Bearer " + t, "Content-Type": "application/json" } })).status, token);
    if (refused !== 423) fail("a start from a watching tab was answered " + refused);
  }
  for (let k = 0; k < tabs.length; k++) {
    const tab = tabs[k];
    await tab.bringToFront();  // a background tab draws no frames, which waitForFunction polls by
    await tab.evaluate(() => { document.getElementById("message").textContent = ""; });
    await tab.click("#estop");
    try {
      await tab.waitForFunction(() => document.getElementById("message").textContent === "emergency stop: stopped", { timeout: 5000, polling: 100 });
    } catch (e) {
      const said = await tab.evaluate(() => document.getElementById("banner").textContent);
      fail(`tab ${k}: E-STOP did not get through in 5 s (the page: "${said}")`);
    }
  }
  await page.bringToFront();
  await page.evaluate(() => document.getElementById("reset").click());
  await page.waitForFunction(() => document.getElementById("status").textContent === "idle", { timeout: 10000, polling: 100 })
    .catch(() => fail("the controlling page's reset did not bring the console back to idle"));
  for (const tab of tabs) await tab.close();
  await page.bringToFront();
  await page.waitForFunction(() => document.getElementById("status").textContent === "idle", { timeout: 10000, polling: 100 });

  step("the server killed");
  // The server killed mid-mission: the page says so within 2 s, and an E-STOP says it failed.
  await page.click("#start");
  // (the new mission's phases: the last one's result cleared first)
  await page.waitForFunction(() => document.getElementById("status").textContent === "running" &&
    !document.getElementById("terminal").dataset.state &&
    document.querySelectorAll("#phases li").length >= 1, { timeout: 60000, polling: 100 });
  server.kill("SIGKILL");
  const killed = Date.now();
  try {
    await page.waitForFunction(() => !document.getElementById("banner").hidden &&
      document.getElementById("banner").textContent.includes("not answering"), { timeout: 2000 });
  } catch (e) {
    fail("2 s after the server was killed the page did not say so");
  }
  const shownAfter = Date.now() - killed;
  await page.click("#estop");
  try {
    await page.waitForFunction(() => document.getElementById("banner").textContent.includes("DID NOT GET THROUGH"), { timeout: 4000 });
  } catch (e) {
    fail("an E-STOP to a killed server was not shown as failed");
  }
  await page.screenshot({ path: path.join(out, "console-server-lost.png") });

  step("the link lost");
  // Over the link (the emulator standing in for the robot): the emulator killed mid-mission,
  // the page says within 2 s that the link is lost.
  const pty = path.join(out, "robot");
  const emulator = spawn(planegrip, ["emulator", "--scene", scene, "--pty", pty]);
  for (let i = 0; i < 300 && !existsSync(pty + ".camera"); i++) await new Promise((r) => setTimeout(r, 100));
  const linked = spawn(planegrip, ["serve", "--link", pty, "--bind", "127.0.0.1:0",
    "--token-file", path.join(out, "token"), "--out", path.join(out, "link-runs")]);
  const linkUrl = await new Promise((resolve, reject) => {
    let text = "";
    linked.stdout.on("data", (d) => {
      text += d;
      const m = text.match(/http:\/\/127\.0\.0\.1:\d+\/\?token=\S+/);
      if (m) resolve(m[0]);
    });
    setTimeout(() => reject(new Error("serve --link printed no URL in 30 s")), 30000);
  });
  let linkShownAfter = -1;
  try {
    await page.goto(linkUrl);
    await page.waitForFunction(() => document.getElementById("status").textContent === "idle", { timeout: 20000 });
    await page.click("#take");
    await page.waitForFunction(() => !document.getElementById("start").disabled, { timeout: 5000 });
    await page.click("#start");
    await page.waitForFunction(() => document.getElementById("link").textContent.startsWith("link: connected"),
                               { timeout: 30000, polling: 100 });
    emulator.kill("SIGKILL");
    const cut = Date.now();
    try {
      await page.waitForFunction(() => !document.getElementById("banner").hidden &&
        document.getElementById("banner").textContent.includes("link to the robot is LOST"), { timeout: 2000, polling: 100 });
      linkShownAfter = Date.now() - cut;
    } catch (e) {
      fail("2 s after the link was cut the page did not say so (banner: \"" +
           (await page.evaluate(() => document.getElementById("banner").textContent)) + "\")");
    }
    await page.waitForFunction(() => document.getElementById("terminal").dataset.state, { timeout: 20000 });
    const lostState = await page.evaluate(() => document.getElementById("terminal").dataset.state);
    if (lostState !== "link_lost") fail("the mission with its link cut ended " + lostState);
    await page.screenshot({ path: path.join(out, "console-link-lost.png") });
  } finally {
    emulator.kill("SIGKILL");
    linked.kill("SIGTERM");
  }
  if (!process.exitCode) {
    console.log("browser test: passed: refused without the token; carried (" + ended.phases.length +
      " phases, 3 views); aborted with the arms stowed; E-STOP from each of 10 tabs; the server's " +
      `loss shown in ${shownAfter} ms; the link's in ${linkShownAfter} ms; screenshot ` + path.join(out, "console.png"));
  }
} catch (e) {
  fail(e.message);
} finally {
  await browser.close();
  server.kill("SIGTERM");
}
