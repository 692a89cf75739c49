// Opens a placekit report in headless Chromium and checks it the way a reader would see it.
//
//   node check_report.mjs REPORT.html SCREENSHOT.png
//
// Fails (exit 1, the reasons on stderr) on: a console error or warning, an uncaught page
// error, any request for something other than the report file itself (the page must be
// self-contained), an <img> that did not load, an inline <svg> figure that rendered empty,
// or a page with no figure at all. On success prints one JSON line: the figures, sections
// and tables found, and the page's size.
import { chromium } from "playwright-core";
import { pathToFileURL } from "node:url";
import { resolve } from "node:path";

const [report, screenshot] = process.argv.slice(2);
if (!report || !screenshot) {
  console.error("usage: node check_report.mjs REPORT.html SCREENSHOT.png");
  process.exit(2);
}
const url = pathToFileURL(resolve(report)).href;
const problems = [];
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
  ],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  page.on("console", (m) => {
    if (m.type() === "error" || m.type() === "warning") {
      problems.push(`console ${m.type()}: ${m.text()}`);
    }
  });
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  page.on("request", (r) => {
    if (r.url() !== url) problems.push(`request for ${r.url()} (the page must need nothing else)`);
  });
  page.on("requestfailed", (r) => problems.push(`request failed: ${r.url()}`));
  const response = await page.goto(url, { waitUntil: "load" });
  if (!response || !response.ok()) problems.push(`cannot open ${url}`);
  const found = await page.evaluate(() => {
    const figures = [...document.querySelectorAll("figure")];
    const empty = [];
    for (const [i, f] of figures.entries()) {
      const svg = f.querySelector("svg");
      const img = f.querySelector("img");
      const box = (svg || img)?.getBoundingClientRect();
      const drawn = svg ? svg.querySelectorAll("rect, path, polyline, line, circle, text").length : 1;
      if (!box || box.width < 50 || box.height < 50 || drawn < 3) {
        empty.push(`figure ${i + 1} (${f.querySelector("figcaption")?.textContent ?? "no caption"})`);
      }
    }
    const broken = [...document.images]
      .filter((im) => !im.complete || im.naturalWidth === 0)
      .map((im) => im.alt || im.src.slice(0, 60));
    return {
      title: document.title,
      sections: [...document.querySelectorAll("section > h2")].map((h) => h.textContent),
      figures: figures.length,
      svgs: document.querySelectorAll("figure svg").length,
      tables: document.querySelectorAll("table").length,
      empty,
      broken,
      width: document.documentElement.scrollWidth,
      height: document.documentElement.scrollHeight,
    };
  });
  for (const f of found.empty) problems.push(`${f} rendered empty`);
  for (const b of found.broken) problems.push(`image not loaded: ${b}`);
  if (found.figures === 0) problems.push("no figure on the page");
  if (found.width > 1280) problems.push(`the page is ${found.width} px wide: it scrolls sideways at 1280 px`);
  await page.screenshot({ path: screenshot, fullPage: true });
  delete found.empty;
  delete found.broken;
  console.log(JSON.stringify(found));
} catch (e) {
  problems.push(`${e}`);
} finally {
  await browser.close();
}
if (problems.length > 0) {
  for (const p of problems) console.error(`${report}: ${p}`);
  process.exit(1);
}
