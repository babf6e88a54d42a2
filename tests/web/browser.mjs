// engram-web in a real browser (Debian's chromium, headless, driven by
// playwright-core), against the running sim pipeline.
//   node browser.mjs URL SCREENSHOT_DIR
// Checks: the camera image changes; the mosaic fills while exploring;
// clicking a node sets that goal (the clustering's answer comes back over
// DDS); pressing and releasing an arrow key sends exactly one override and
// then a stop (the planner's operator commands); a help request shows the
// banner. Prints figures: camera to screen and key to decision latency.
import { chromium } from "playwright-core";
import { mkdirSync } from "node:fs";

const [url, shots] = process.argv.slice(2);
mkdirSync(shots, { recursive: true });
let failures = 0;
const pass = (m) => console.log(`PASS: ${m}`);
const fail = (m) => { console.log(`FAIL: ${m}`); failures++; };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const pct = (v, q) => { const s = [...v].sort((a, b) => a - b); return s.length ? s[Math.min(s.length - 1, Math.floor(q * s.length))] : NaN; };

const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: ["--no-sandbox"] });
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  page.on("pageerror", (e) => fail(`page error: ${e.message}`));
  await page.goto(url);
  await page.waitForFunction(() => window.engram && window.engram.events > 0, null, { timeout: 15000 });
  pass("the page opened with the token and receives the event stream");

  // 1. The camera image changes over time.
  await page.waitForFunction(() => window.engram.framesShown > 0, null, { timeout: 15000 });
  const seq0 = await page.evaluate(() => window.engram.lastSeq);
  await sleep(1500);
  const seq1 = await page.evaluate(() => window.engram.lastSeq);
  seq1 > seq0 ? pass(`the camera image changes (frame ${seq0} -> ${seq1})`) : fail(`the camera image stays at frame ${seq0}`);

  // 2. Explore: the mosaic fills.
  await page.click('button[data-mode="explore"]');
  await page.waitForFunction(() => window.engram.state?.robot?.mode === "explore", null, { timeout: 10000 });
  pass("the explore button set the mode (the planner says so)");
  await page.waitForFunction(() => (window.engram.state?.mosaic?.nodes ?? 0) >= 20, null, { timeout: 30000 }).catch(() => {});
  const nodes = await page.evaluate(() => window.engram.state?.mosaic?.nodes ?? 0);
  nodes >= 20 ? pass(`the memory mosaic fills while exploring (${nodes} nodes)`) : fail(`the mosaic has ${nodes} nodes`);
  // Each place as it looks: the nodes' colour exemplars, not their whitened prototypes.
  const ex = await page.evaluate(() => window.engram.state?.mosaic?.exemplars ?? 0);
  ex >= nodes * 0.9 ? pass(`the mosaic draws ${ex} of ${nodes} places in colour, as they look`) : fail(`only ${ex} of ${nodes} tiles are colour exemplars`);
  const colourful = await page.evaluate(() => {
    const c = document.getElementById("mosaic");
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let tinted = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.max(d[i], d[i + 1], d[i + 2]) - Math.min(d[i], d[i + 1], d[i + 2]) > 24) ++tinted;
    return tinted / (d.length / 4);
  });
  colourful > 0.05 ? pass(`the mosaic is in colour (${(colourful * 100).toFixed(0)}% of its pixels tinted)`) : fail(`the mosaic is grey (${(colourful * 100).toFixed(1)}% tinted)`);
  const where = await page.textContent("#where");
  /view at \d+\.\d{3} from node \d+/.test(where) ? pass(`the page shows the view's nearest distance: "${where}"`) : fail(`no view distance in "${where}"`);
  await page.screenshot({ path: `${shots}/explore.png` });

  // 3. Clicking a node sets that goal: the clustering answers on memory/goal_node.
  const m = await page.evaluate(() => window.engram.state.mosaic);
  const node = Math.min(5, m.nodes - 1);
  const box = await page.locator("#mosaic").boundingBox();
  const canvas = await page.evaluate(() => ({ w: document.getElementById("mosaic").width, h: document.getElementById("mosaic").height }));
  const sx = box.width / canvas.w, sy = box.height / canvas.h;
  const tileW = m.thumb_w * 3, tileH = m.thumb_h * 3;
  await page.mouse.click(box.x + ((node % m.cols) * tileW + tileW / 2) * sx, box.y + (Math.floor(node / m.cols) * tileH + tileH / 2) * sy);
  const answered = await page
    .waitForFunction((n) => window.engram.state?.goal?.node === n && window.engram.state.goal.valid, node, { timeout: 10000 })
    .then(() => true, () => false);
  answered ? pass(`clicking node ${node} set it as the goal (answered over DDS)`) : fail(`no goal answer for node ${node}: ${JSON.stringify(await page.evaluate(() => window.engram.state.goal))}`);

  // 4. A short press of an arrow key: one override, then a stop.
  await page.click('button[data-mode="teleop"]');
  await page.waitForFunction(() => window.engram.state?.robot?.mode === "teleop", null, { timeout: 10000 });
  const before = await page.evaluate(() => Date.now());
  await page.keyboard.down("ArrowLeft");
  await sleep(120);
  await page.keyboard.up("ArrowLeft");
  await sleep(1500);
  const ops = await page.evaluate((t) => (window.engram.state.log || []).filter((c) => c.source === "operator" && c.t_ms >= t).reverse(), before);
  const actions = ops.map((c) => c.action);
  JSON.stringify(actions) === JSON.stringify(["spin_left", "stop"])
    ? pass("a short arrow-key press made exactly one override, then a stop")
    : fail(`operator commands after the key press: ${JSON.stringify(actions)}`);
  const keyLatency = ops.length ? ops[0].t_ms - before : NaN;
  // Key to the planner's decision, measured over ten presses.
  const lat = [];
  for (let i = 0; i < 10; i++) {
    const t = await page.evaluate(() => Date.now());
    await page.keyboard.down("ArrowRight");
    await sleep(60);
    await page.keyboard.up("ArrowRight");
    await page.waitForFunction((t0) => (window.engram.state.log || []).some((c) => c.source === "operator" && c.action === "spin_right" && c.t_ms >= t0), t, { timeout: 5000 }).catch(() => {});
    const c = await page.evaluate((t0) => (window.engram.state.log || []).filter((x) => x.source === "operator" && x.action === "spin_right" && x.t_ms >= t0).pop(), t);
    if (c) lat.push(c.t_ms - t);
    await sleep(300);
  }

  // 5. A help request shows the banner: in seek mode, a photo of no known
  // place (a flat grey card, made as a PNG by the page's own canvas). The
  // goal is cleared first, so that no help request about node 5 can stand
  // in for the answer to the photo.
  await page.click("#goal-clear");
  await page.waitForFunction(() => window.engram.state?.goal && !window.engram.state.goal.valid && !window.engram.state.goal.unknown_place, null, { timeout: 10000 });
  await page.click('button[data-mode="seek"]');
  await page.waitForFunction(() => window.engram.state?.robot?.mode === "seek", null, { timeout: 10000 });
  const helpBefore = await page.evaluate(() => window.engram.state?.help?.seq ?? 0);
  const card = await page.evaluate(() => {
    const c = document.createElement("canvas");
    c.width = 64, c.height = 48;
    const g = c.getContext("2d");
    g.fillStyle = "#808080";
    g.fillRect(0, 0, c.width, c.height);
    return c.toDataURL("image/png").split(",")[1];
  });
  await page.setInputFiles("#goal-photo", { name: "card.png", mimeType: "image/png", buffer: Buffer.from(card, "base64") });
  const accepted = await page.waitForFunction(() => /^goal: the photo|refused/.test(document.getElementById("goal-info").textContent), null, { timeout: 10000 })
    .then(() => page.textContent("#goal-info"), () => "no answer to the upload");
  accepted === "goal: the photo card.png"
    ? pass("the server accepted the goal photo")
    : fail(`the goal photo: ${accepted} (${await page.textContent("#status")})`);
  const unknown = await page.waitForFunction(() => window.engram.state?.goal?.unknown_place === true, null, { timeout: 10000 }).then(() => true, () => false);
  unknown ? pass("the clustering answered that no place looks like the photo") : fail(`the goal answer to the photo: ${JSON.stringify(await page.evaluate(() => window.engram.state.goal))}`);
  const banner = await page
    .waitForFunction((s) => (window.engram.state?.help?.seq ?? 0) > s && !document.getElementById("help").classList.contains("hidden"), helpBefore, { timeout: 15000 })
    .then(() => true, () => false);
  const reason = banner ? await page.textContent("#help-reason") : "";
  banner && reason.endsWith("no path")
    ? pass(`the photo's help request shows the banner: "${reason}"`)
    : fail(`no help banner for the photo: ${reason || JSON.stringify(await page.evaluate(() => window.engram.state.help))}`);
  await page.screenshot({ path: `${shots}/help.png` });

  // Figures: camera capture to the browser's paint, over what was shown.
  const cam = await page.evaluate(() => window.engram.cameraLatencyMs);
  console.log(`FIGURE: camera to screen over ${cam.length} frames: p50 ${pct(cam, 0.5).toFixed(1)} ms, p99 ${pct(cam, 0.99).toFixed(1)} ms`);
  console.log(`FIGURE: key press to the planner's decision: first ${keyLatency} ms; ten presses p50 ${pct(lat, 0.5)} ms, max ${Math.max(...lat)} ms`);
  await page.screenshot({ path: `${shots}/page.png`, fullPage: true });
} catch (e) {
  fail(`the browser test stopped: ${e.message}`);
} finally {
  await browser.close();
}
console.log(failures ? `${failures} failed` : "all passed");
process.exit(failures ? 1 : 0);
