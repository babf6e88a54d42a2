// engram-web's fleet page in a real browser (Debian's chromium through
// playwright-core), against several robots on one domain.
//   node fleet.mjs URL ROBOTS SCREENSHOT_DIR   (ROBOTS: a,b,c)
// Checks: a tile per robot; each tile's camera updates at least twice a
// second; a tile shows its robot's mode; clicking a tile opens that robot's
// own page, which speaks to that robot.
import { chromium } from "playwright-core";
import { mkdirSync } from "node:fs";

const [url, robotsArg, shots] = process.argv.slice(2);
const robots = robotsArg.split(",");
mkdirSync(shots, { recursive: true });
let failures = 0;
const pass = (m) => console.log(`PASS: ${m}`);
const fail = (m) => { console.log(`FAIL: ${m}`); failures++; };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: ["--no-sandbox"] });
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  page.on("pageerror", (e) => fail(`page error: ${e.message}`));
  await page.goto(url);
  const n = robots.length;
  await page.waitForFunction((n) => document.querySelectorAll(".tile").length >= n, n, { timeout: 60000 }).catch(() => {});
  console.log(`   the page says: ${await page.evaluate(() => document.getElementById("summary").textContent)}`);
  const names = await page.evaluate(() => [...document.querySelectorAll(".tile")].map((t) => t.dataset.robot).sort());
  JSON.stringify(names) === JSON.stringify([...robots].sort()) ? pass(`a tile per robot: ${names.join(", ")}`) :
    fail(`tiles ${names.join(", ")}, wanted ${robots.join(", ")}`);

  // Each tile's camera: frames shown over 4 s.
  await page.waitForFunction((rs) => rs.every((r) => (window.engram.frames[r] ?? 0) > 0), robots, { timeout: 20000 }).catch(() => {});
  const f0 = await page.evaluate(() => ({ ...window.engram.frames }));
  await sleep(4000);
  const f1 = await page.evaluate(() => ({ ...window.engram.frames }));
  for (const r of robots) {
    const rate = ((f1[r] ?? 0) - (f0[r] ?? 0)) / 4;
    rate >= 2 ? pass(`${r}'s tile camera updates ${rate.toFixed(1)} times a second`) :
      fail(`${r}'s tile camera updates ${rate.toFixed(1)} times a second (want >= 2)`);
  }
  const modes = await page.evaluate(() => [...document.querySelectorAll(".tile .meta")].map((m) => m.textContent));
  modes.every((m) => /mode (idle|explore|seek|teleop)/.test(m)) ? pass(`each tile shows its robot's mode: ${modes.join(" | ")}`) :
    fail(`tiles' modes: ${modes.join(" | ")}`);
  await page.screenshot({ path: `${shots}/fleet.png` });

  // A click opens that robot's page, which speaks to that robot.
  const pick = robots[robots.length - 1];
  await Promise.all([page.waitForNavigation(), page.click(`.tile[data-robot="${pick}"]`)]);
  await page.waitForFunction(() => window.engram?.state?.robot_name, null, { timeout: 15000 }).catch(() => {});
  const name = await page.evaluate(() => window.engram?.state?.robot_name);
  await page.screenshot({ path: `${shots}/fleet-robot.png` });
  name === pick ? pass(`clicking ${pick}'s tile opens ${pick}'s page (${page.url()})`) :
    fail(`clicking ${pick}'s tile opened the page of '${name}' at ${page.url()}`);
} catch (e) {
  fail(`the browser test stopped: ${e.message}`);
} finally {
  await browser.close();
}
process.exit(failures ? 1 : 0);
