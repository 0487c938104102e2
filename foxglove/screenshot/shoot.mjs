#!/usr/bin/env node
// Screenshot of foxglove/ssm.json on a recorded bag, rendered by Foxglove Studio 1.48 (the
// open-source core, npm @foxglove/studio-base@1.48.0, MPL-2.0) in headless Debian Chromium.
//
// Not part of ./scripts/test or CI: it needs `npm ci` here (~200 MB, the prebuilt Studio
// bundle) and Debian's chromium. See README.md beside this file.
//
//   node shoot.mjs --bag RUN/bag/bag_0.mcap --time 3.0 --out ../../docs/img/foxglove_layout.png
//
// It serves this folder's host page, the Studio bundle, React 17, the layout and the bag on
// 127.0.0.1 (an ephemeral port; the bag as a range-readable "remote file", Studio's
// remote-file data source), opens
//   /?ds=remote-file&ds.url=<bag>&layoutId=ssm&time=<RFC 3339 of --time>
// (Studio's own deep-link parameters: data source, layout, seek), waits until the bag is
// loaded and the panels have drawn, and saves a PNG of the window. Panels that report an
// error or an unknown type are printed, so the caption can say exactly what rendered.
import { createServer } from "node:http";
import { existsSync, statSync, writeFileSync } from "node:fs";
import { dirname, resolve, join } from "node:path";
import { fileURLToPath } from "node:url";
import { parseArgs } from "node:util";
import send from "send";
import { chromium } from "playwright-core";

const here = dirname(fileURLToPath(import.meta.url));
const repo = resolve(here, "..", "..");

function die(message) {
  console.error(`foxglove screenshot: ${message}`);
  process.exit(2);
}

let parsed;
try {
  parsed = parseArgs({
    options: {
      bag: { type: "string" },
      layout: { type: "string", default: join(repo, "foxglove", "ssm.json") },
      out: { type: "string", default: join(repo, "docs", "img", "foxglove_layout.png") },
      time: { type: "string", default: "3" },
      width: { type: "string", default: "1600" },
      height: { type: "string", default: "1000" },
      chromium: { type: "string", default: "/usr/bin/chromium" },
      "timeout-s": { type: "string", default: "240" },
      "settle-s": { type: "string", default: "5" },
      verbose: { type: "boolean", default: false },
      "keep-sidebar": { type: "boolean", default: false },
    },
  });
} catch (err) {
  die(`${err.message} (options: --bag --time --out --layout --width --height --chromium --keep-sidebar --timeout-s --settle-s --verbose)`);
}
const opts = parsed.values;
if (!opts.bag) die("--bag RUN/bag/bag_0.mcap is required (a bag recorded by ./scripts/run)");
if (!opts.bag.endsWith(".mcap") || !existsSync(opts.bag) || !statSync(opts.bag).isFile()) {
  die(`--bag ${opts.bag}: not an .mcap file (give RUN/bag/bag_0.mcap)`);
}
if (!existsSync(opts.layout)) die(`--layout ${opts.layout}: no such file`);
if (!existsSync(opts.chromium)) {
  die(`--chromium ${opts.chromium}: no such file (apt-get install chromium)`);
}
const studioAssets = join(here, "node_modules", "@foxglove", "studio-base", "assets");
if (!existsSync(join(studioAssets, "index.js"))) die(`no Studio bundle in ${studioAssets}: run npm ci in ${here}`);
const num = (name, lo, hi) => {
  const v = Number(opts[name]);
  if (!Number.isFinite(v) || v < lo || v > hi) die(`--${name} ${opts[name]}: expected a number in [${lo}, ${hi}]`);
  return v;
};
const timeS = num("time", 0, 1e9);
const width = num("width", 400, 4000);
const height = num("height", 300, 4000);
const timeoutMs = 1000 * num("timeout-s", 10, 3600);
const settleMs = 1000 * num("settle-s", 0, 600);

// Routes: path prefix -> [root folder, file] or [root folder] (rest of the path under it).
const routes = [
  ["/studio/", studioAssets],
  ["/react/", join(here, "node_modules", "react", "umd")],
  ["/react-dom/", join(here, "node_modules", "react-dom", "umd")],
];
const files = {
  "/": join(here, "index.html"),
  "/host.js": join(here, "host.js"),
  "/layout.json": resolve(opts.layout),
  "/bag.mcap": resolve(opts.bag),
};
const server = createServer((req, res) => {
  const path = new URL(req.url, "http://127.0.0.1").pathname;
  if (path === "/favicon.ico") {
    res.statusCode = 204;
    res.end();
    return;
  }
  const file = files[path];
  if (file) {
    send(req, file, { acceptRanges: true, cacheControl: false }).pipe(res);
    return;
  }
  for (const [prefix, root] of routes) {
    if (path.startsWith(prefix)) {
      send(req, path.slice(prefix.length), { root, cacheControl: false }).pipe(res);
      return;
    }
  }
  console.log(`(server: no ${path}, answered 404)`);
  res.statusCode = 404;
  res.end();
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const base = `http://127.0.0.1:${server.address().port}`;

const seekTo = new Date(timeS * 1000).toISOString(); // the bag's log time is sim time from 0
const url = `${base}/?ds=remote-file&ds.url=${encodeURIComponent(`${base}/bag.mcap`)}&layoutId=ssm&time=${encodeURIComponent(seekTo)}`;

const browser = await chromium.launch({
  executablePath: opts.chromium,
  // This machine's flags for Debian Chromium (docs of the machine); the SwiftShader pair gives
  // the Image panel (a WebGL renderer) a software GL context without a GPU.
  args: [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
  ],
});
let failed = false;
let badInput;
let page;
const problems = [];
const subscriptions = []; // the 3D renderer's (Image panel's) debug line of its topics
try {
  const context = await browser.newContext({ viewport: { width, height }, deviceScaleFactor: 1 });
  page = await context.newPage();
  page.on("pageerror", (err) => problems.push(`page error: ${err.message}`));
  page.on("console", (msg) => {
    if (msg.type() === "error") problems.push(`console error: ${msg.text()}`);
    else if (msg.text().startsWith("Subscribing to [")) subscriptions.push(msg.text());
    else if (opts.verbose) console.log(`console ${msg.type()}: ${msg.text()}`);
  });
  page.on("response", (res) => {
    if (res.status() >= 400) problems.push(`HTTP ${res.status()}: ${res.url()}`);
  });
  await page.goto(url, { waitUntil: "load", timeout: timeoutMs });
  await page.waitForFunction(() => window.ssmHostReady || window.ssmHostError, null, { timeout: timeoutMs });
  const hostError = await page.evaluate(() => window.ssmHostError);
  if (hostError) throw new Error(hostError);
  // Loaded: the data-source sidebar shows the bag's end time; refuse a seek target past it.
  const endHandle = await page.waitForFunction(() => {
    const m = /End time\s*([0-9.]+)/i.exec(document.body.innerText);
    return m ? parseFloat(m[1]) : undefined;
  }, null, { timeout: timeoutMs, polling: 500 });
  const endS = await endHandle.jsonValue();
  if (timeS > endS) {
    badInput = `--time ${timeS}: the bag ends at ${endS} s (allowed 0..${endS})`;
    throw new Error(badInput);
  }
  // Seeked: the playback bar's timestamp shows the seek target (seconds, TIME_FORMAT SEC).
  await page.waitForFunction(
    (t) => [...document.querySelectorAll("input")].some((el) => el.value && Math.abs(parseFloat(el.value) - t) < 0.05),
    timeS,
    { timeout: timeoutMs, polling: 500 },
  );
  if (!opts["keep-sidebar"]) {
    await page.click('[data-sidebar-key="connection"]'); // a click on the open tab closes it
  }
  // Settled: the panels load the whole bag for the plots in the background; wait for the
  // first two screenshots 2 s apart that are identical (playback is paused after the seek).
  await page.waitForTimeout(settleMs);
  let last = await page.screenshot();
  for (const deadline = Date.now() + timeoutMs; ; ) {
    await page.waitForTimeout(2000);
    const now = await page.screenshot();
    if (now.equals(last)) break;
    if (Date.now() > deadline) throw new Error(`the page did not settle in ${opts["timeout-s"]} s`);
    last = now;
  }
  writeFileSync(opts.out, last);
  console.log(`wrote ${opts.out} (${width}x${height}), paused at ${timeS} s of the bag`);
  // What each panel shows: its title, and the errors Studio marks on it.
  const panels = await page.evaluate(() =>
    [...document.querySelectorAll(".mosaic-window")].map((w) => ({
      title: (w.innerText || "").split("\n")[0],
      unknownType: /Unknown panel type/i.test(w.innerText || ""),
      flaggedSeries: w.querySelectorAll('[class*="errorIcon"]').length,
      canvases: w.querySelectorAll("canvas").length,
    })),
  );
  for (const p of panels) {
    const notes = [];
    if (p.unknownType) notes.push("unknown panel type");
    if (p.flaggedSeries) notes.push(`${p.flaggedSeries} series flagged (Studio's legend error icon)`);
    console.log(`panel "${p.title}": ${p.canvases} canvas(es)${notes.length ? "; " + notes.join("; ") : ""}`);
  }
  if (subscriptions.length) console.log(`the Image panel's renderer, last: ${subscriptions.at(-1)}`);
  for (const p of problems) console.log(p);
} catch (err) {
  failed = true;
  console.error(`foxglove screenshot: ${err.message}`);
  if (badInput) {
    await browser.close();
    server.close();
    process.exit(2);
  }
  for (const p of problems) console.error(p);
  if (page) {
    const debugPng = opts.out.replace(/\.png$/, "") + ".failed.png";
    await page.screenshot({ path: debugPng }).catch(() => {});
    console.error(`what the page showed: ${debugPng}`);
  }
} finally {
  await browser.close();
  server.close();
}
process.exit(failed ? 1 : 0);
