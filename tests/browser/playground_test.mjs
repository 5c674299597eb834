// The playground in a real browser: Debian's Chromium (headless, no sandbox,
// no background networking) driven by playwright-core, against a live ikd on
// ephemeral loopback ports. For a reachable, a too-far and a too-close target
// the pointer is moved onto the target, and the badge and the drawn end
// effector read from the DOM must equal a direct gRPC Solve of the same
// target (the `ik` CLI with --json). One screenshot per case goes to
// IK_ARTIFACT_DIR. Then the coalescing (at most one request in flight) and
// the tutorial replay (the bend never flips) are checked.
//
// Environment: IK_IKD, IK_IK (built binaries), IK_ARTIFACT_DIR (screenshots),
// IK_CHROMIUM (default /usr/bin/chromium). Exit 0 pass, 1 fail, 77 skipped
// (no Chromium).
import { execFileSync } from "node:child_process";
import { mkdirSync } from "node:fs";
import { join } from "node:path";
import assert from "node:assert/strict";
import { launchChromium, onlyLoopbackIkd, requireChromium, startIkd } from "./harness.mjs";

const IKD = process.env.IK_IKD;
const IK = process.env.IK_IK;
const ARTIFACTS = process.env.IK_ARTIFACT_DIR || ".";

requireChromium("the playground browser test");
assert.ok(IKD && IK, "IK_IKD and IK_IK must name the built ikd and ik");
mkdirSync(ARTIFACTS, { recursive: true });

// The gRPC answer for the page's default request at `target`.
function grpcSolve(server, target) {
  const out = execFileSync(IK, ["solve", "--server", server, "--upper", "104",
                                "--lower", "185", "--bend", "positive",
                                "--reference-direction", "1,0",
                                "--target", `${target.x},${target.y}`, "--json"],
                           { encoding: "utf8", timeout: 20000 });
  return JSON.parse(out);
}

const ikd = await startIkd(IKD);
const browser = await launchChromium();
let failed = false;
try {
  const page = await browser.newPage({ viewport: { width: 1100, height: 800 } });
  // Nothing but the ikd under test may be contacted.
  await onlyLoopbackIkd(page, ikd.http);
  const pageErrors = [];
  page.on("pageerror", (error) => pageErrors.push(String(error)));
  await page.goto(`http://${ikd.http}/`);
  assert.equal(await page.title(), "ikd playground: two-bone IK");

  const readDom = () => page.evaluate(() => {
    const readout = document.getElementById("readout").dataset;
    const end = document.getElementById("end");
    return {
      busy: readout.busy,
      outcome: readout.outcome,
      target: { x: Number(readout.targetX), y: Number(readout.targetY) },
      end: { x: Number(readout.endX), y: Number(readout.endY) },
      drawnEnd: { x: Number(end.getAttribute("cx")), y: Number(end.getAttribute("cy")) },
      endData: { x: Number(end.dataset.x), y: Number(end.dataset.y) },
      badge: document.getElementById("badge").textContent,
      badgeOutcome: document.getElementById("badge").dataset.outcome,
      miss: Number(readout.miss),
      shoulderDeg: Number(readout.shoulderDeg),
      elbowDeg: Number(readout.elbowDeg),
    };
  });

  // Moves the pointer onto world point (x, y) and waits for the answer.
  async function pointAt(x, y) {
    const client = await page.evaluate(([x, y]) => window.playground.worldToClient(x, y),
                                       [x, y]);
    await page.mouse.move(client.x, client.y, { steps: 8 });
    await page.waitForFunction(() => document.getElementById("readout").dataset.busy === "false");
    return readDom();
  }

  const cases = [
    { name: "reachable", x: 150, y: 160, outcome: "REACHED" },
    { name: "too_far", x: 300, y: 200, outcome: "TOO_FAR" },
    { name: "too_close", x: 30, y: -25, outcome: "TOO_CLOSE" },
  ];
  for (const c of cases) {
    const dom = await pointAt(c.x, c.y);
    // The page solved the point under the pointer (to the pixel).
    assert.ok(Math.hypot(dom.target.x - c.x, dom.target.y - c.y) < 2,
              `${c.name}: solved ${JSON.stringify(dom.target)} for (${c.x}, ${c.y})`);
    const grpc = grpcSolve(ikd.grpc, dom.target);
    assert.equal(grpc.outcome, c.outcome, `${c.name}: gRPC outcome`);
    assert.equal(dom.badge, grpc.outcome, `${c.name}: badge text`);
    assert.equal(dom.badgeOutcome, grpc.outcome, `${c.name}: badge colour`);
    const grpcEnd = { x: grpc.pose.end?.x ?? 0, y: grpc.pose.end?.y ?? 0 };
    // Exact: JSON doubles round-trip, and so do the DOM's number strings.
    assert.deepEqual(dom.end, grpcEnd, `${c.name}: end effector`);
    assert.deepEqual(dom.endData, grpcEnd, `${c.name}: #end data-x/-y`);
    assert.deepEqual(dom.drawnEnd, grpcEnd, `${c.name}: #end cx/cy`);
    assert.equal(dom.miss, grpc.missDistance ?? 0, `${c.name}: miss distance`);
    const degrees = (r) => ((r ?? 0) * 180) / Math.PI;
    assert.ok(Math.abs(dom.shoulderDeg - degrees(grpc.pose.shoulderAngle)) < 1e-9);
    assert.ok(Math.abs(dom.elbowDeg - degrees(grpc.pose.elbowAngle)) < 1e-9);
    const shot = join(ARTIFACTS, `playground_${c.name}.png`);
    await page.screenshot({ path: shot });
    console.log(`ok ${c.name}: ${dom.badge} end=(${dom.end.x}, ${dom.end.y}) ` +
                `miss=${dom.miss} -> ${shot}`);
  }

  // Coalescing: a fast sweep never has two requests in flight, and the last
  // answer drawn is for the last pointer position.
  await page.evaluate(() => { window.playground.stats.maxInFlight = 0; });
  const sweepEnd = await page.evaluate(() => window.playground.worldToClient(-200, 120));
  await page.mouse.move(sweepEnd.x, sweepEnd.y, { steps: 60 });
  await page.waitForFunction(() => document.getElementById("readout").dataset.busy === "false");
  const stats = await page.evaluate(() => window.playground.stats);
  assert.equal(stats.maxInFlight, 1, `at most one request in flight: ${JSON.stringify(stats)}`);
  const last = await readDom();
  assert.ok(Math.hypot(last.target.x + 200, last.target.y - 120) < 2,
            `last answer is for the last pointer position: ${JSON.stringify(last.target)}`);
  console.log(`ok coalescing: ${stats.sent} requests for a 60-step sweep, max in flight 1`);

  // Bad input from the controls: the server's message, shown as it is.
  await page.fill("#upper-length", "-1");
  await page.waitForFunction(() => document.getElementById("readout").dataset.busy === "false" &&
                                   document.getElementById("badge").dataset.outcome === "ERROR");
  const errorText = await page.textContent("#error");
  assert.equal(errorText, "400 INVALID_ARGUMENT: limb.upper_length must be finite and > 0 " +
                          "(at most 1e+300), got -1");
  console.log(`ok bad input: ${errorText}`);

  // The tutorial replay (it resets the lengths): the triangle, out of reach, through the too-close
  // zone; the positive bend never flips (elbow angle never negative).
  await page.evaluate(() => {
    window.replaySeen = [];
    new MutationObserver(() => {
      const d = document.getElementById("readout").dataset;
      window.replaySeen.push({ outcome: d.outcome, elbowDeg: Number(d.elbowDeg) });
    }).observe(document.getElementById("readout"), { attributes: true,
                                                     attributeFilter: ["data-solves"] });
  });
  await page.click("#replay");
  // Mid-replay, in the too-close zone (the caption says so).
  await page.waitForFunction(
      () => document.getElementById("replay-caption").textContent.includes("too-close") &&
            document.getElementById("readout").dataset.outcome === "TOO_CLOSE",
      null, { timeout: 60000 });
  await page.screenshot({ path: join(ARTIFACTS, "playground_replay_too_close.png") });
  await page.waitForFunction(() => !document.getElementById("replay").disabled,
                             null, { timeout: 120000 });
  const seen = await page.evaluate(() => window.replaySeen);
  const outcomes = new Set(seen.map((s) => s.outcome));
  for (const outcome of ["REACHED", "TOO_FAR", "TOO_CLOSE"]) {
    assert.ok(outcomes.has(outcome), `replay reaches ${outcome}: ${[...outcomes]}`);
  }
  const flipped = seen.filter((s) => s.elbowDeg < 0);
  assert.equal(flipped.length, 0, `the bend flipped: ${JSON.stringify(flipped.slice(0, 3))}`);
  assert.ok(seen.some((s) => s.outcome === "TOO_CLOSE" && s.elbowDeg === 180),
            "folded at +180 degrees in the too-close zone");
  await page.screenshot({ path: join(ARTIFACTS, "playground_replay.png") });
  console.log(`ok replay: ${seen.length} answers, outcomes ${[...outcomes].join(" ")}, no flip`);
  assert.deepEqual(pageErrors, [], "no script errors on the page");
} catch (error) {
  failed = true;
  console.error(`FAIL: ${error.stack || error}`);
} finally {
  await browser.close();
  ikd.child.kill("SIGTERM");
}
process.exit(failed ? 1 : 0);
