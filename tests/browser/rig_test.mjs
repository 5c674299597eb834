// The rig playground (client/web/rig.html) in a real browser: Debian's
// Chromium against a live ikd on ephemeral loopback ports. The page poses a
// three.js skeleton with POST /v1/solve_joints:batch answers; everything
// here is read back from three.js (bones' matrixWorld, local quaternions)
// after the page applied the answer, so it checks that ikd's convention
// (M' = M * R(q), local' = local * q) and a real engine's skeleton maths
// agree, on a plain, a mirrored, a scaled and a mirrored-and-scaled limb:
//   - reachable targets: the end bone's world position equals the target
//     within 1e-9 relative (REACHED); too far: it lies on the root -> target
//     ray, short of the target (TOO_FAR);
//   - the elbow lies in the root-target-pole plane, on the pole's side;
//   - twist turns the elbow about root -> target by the angle, right-handed
//     in the root's coordinates (left-handed in model space under a mirror);
//   - weight interpolates the corrections from the identity (nlerp), weight 0
//     is the rest pose; elbow limits hold the bend at the limit (LIMITED);
//     an end rotation sets the end bone's world rotation;
//   - a handle dragged by the pointer moves in the plane facing the camera
//     (Shift and the wheel: along the view direction), at most one request
//     is in flight, and a refused request shows the gateway's message
//     without breaking the page.
// Screenshots go to IK_ARTIFACT_DIR (rig_*.png).
//
// Environment: IK_IKD (built ikd), IK_ARTIFACT_DIR, IK_CHROMIUM (default
// /usr/bin/chromium). Exit 0 pass, 1 fail, 77 skipped (no Chromium).
import { mkdirSync } from "node:fs";
import { join } from "node:path";
import assert from "node:assert/strict";
import { launchChromium, onlyLoopbackIkd, requireChromium, startIkd } from "./harness.mjs";

const IKD = process.env.IK_IKD;
const ARTIFACTS = process.env.IK_ARTIFACT_DIR || ".";
requireChromium("the rig browser test");
assert.ok(IKD, "IK_IKD must name the built ikd");
mkdirSync(ARTIFACTS, { recursive: true });

// Relative tolerance of positions read back from three.js (doubles).
const kRelative = 1e-9;
// Angles (radians) read back from three.js.
const kAngle = 1e-9;

// --- small vector algebra on [x, y, z] arrays ---------------------------------
const sub = (a, b) => a.map((v, i) => v - b[i]);
const add = (a, b) => a.map((v, i) => v + b[i]);
const scale = (a, s) => a.map((v) => v * s);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                         a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.hypot(...a);
const unit = (a) => scale(a, 1 / norm(a));
const perpendicular = (a, u) => sub(a, scale(u, dot(a, u)));
const fmt = (a) => `(${a.map((v) => v.toFixed(4)).join(", ")})`;

// A Frame3 (JSON) as a function mapping model space to the frame's
// coordinates: solves [x y z] c = p - origin (Cramer's rule).
function toFrameCoordinates(frame) {
  const v = (w) => [w.x || 0, w.y || 0, w.z || 0];
  const [x, y, z, o] = [v(frame.xAxis), v(frame.yAxis), v(frame.zAxis), v(frame.origin)];
  const det = dot(x, cross(y, z));
  return (p) => {
    const d = sub(p, o);
    return [dot(d, cross(y, z)) / det, dot(x, cross(d, z)) / det, dot(x, cross(y, d)) / det];
  };
}

// Interior bend (0 straight, pi folded) of root -> elbow -> end.
function bendOf(root, elbow, end) {
  const a = sub(root, elbow);
  const b = sub(end, elbow);
  return Math.PI - Math.atan2(norm(cross(a, b)), dot(a, b));
}

// Signed angle from a to b about unit axis u (right-handed).
const signedAngle = (a, b, u) => Math.atan2(dot(u, cross(a, b)), dot(a, b));

// Quaternions as three.js arrays [x, y, z, w].
function quatMultiply(a, b) {
  const [ax, ay, az, aw] = a;
  const [bx, by, bz, bw] = b;
  return [aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
          aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz];
}
const quatConjugate = (q) => [-q[0], -q[1], -q[2], q[3]];
function quatMatrix([x, y, z, w]) {  // columns
  return [[1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)],
          [2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w)],
          [2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)]];
}
const quatDistance = (a, b) => Math.min(norm4(a.map((v, i) => v - b[i])),
                                        norm4(a.map((v, i) => v + b[i])));
const norm4 = (q) => Math.hypot(...q);

const ikd = await startIkd(IKD);
const browser = await launchChromium();
let failed = false;
try {
  const page = await browser.newPage({ viewport: { width: 1200, height: 820 } });
  await onlyLoopbackIkd(page, ikd.http);
  const pageErrors = [];
  page.on("pageerror", (error) => pageErrors.push(String(error)));

  // The planar page links here.
  await page.goto(`http://${ikd.http}/`);
  await page.click("a[href='rig.html']");
  await page.waitForFunction(() => window.rig !== undefined);
  assert.equal(await page.title(), "ikd rig playground: SolveJoints on a three.js skeleton");
  await page.evaluate(() => window.rig.idle());
  const firstError = await page.evaluate(() => document.getElementById("error").hidden
                                                ? null : document.getElementById("error").textContent);
  assert.equal(firstError, null, "the first request was answered");
  assert.ok(await page.evaluate(() => window.rig.drawn), "WebGL draws the rig");
  assert.ok(await page.evaluate(() => Number(document.getElementById("readout").dataset.solves) >= 1));
  // The picture for the docs (docs/rig-playground.png), from the default
  // camera: three limbs reaching, the left arm too far.
  await page.evaluate(async () => {
    const r = window.rig;
    r.setTarget("rightArm", { x: -0.35, y: 1.25, z: 0.3 });
    r.setTarget("leftArm", { x: 0.75, y: 1.95, z: 0.25 });
    r.setTarget("rightLeg", { x: -0.2, y: 0.45, z: 0.35 });
    r.setTarget("leftLeg", { x: 0.14, y: 0.22, z: -0.1 });
    await r.idle();
  });
  await page.waitForTimeout(200);  // a frame drawn after the answer
  await page.screenshot({ path: join(ARTIFACTS, "rig.png") });

  const names = await page.evaluate(() => window.rig.limbNames);
  assert.deepEqual(names, ["rightArm", "leftArm", "rightLeg", "leftLeg"]);
  const state = (name) => page.evaluate((n) => window.rig.state(n), name);
  const setTarget = (name, p) =>
    page.evaluate(([n, p]) => window.rig.setTarget(n, { x: p[0], y: p[1], z: p[2] }), [name, p]);
  const setLimb = (name, settings) =>
    page.evaluate(([n, s]) => window.rig.set(n, s), [name, settings]);
  const defaults = { twist: 0, weight: 1, soften: 0, limits: null, endRotation: null };

  // --- reach: REACHED on the target, TOO_FAR on the ray, elbow toward pole --
  const directions = [[0, -0.3, 1], [-0.8, 0.4, 0.5], [0.3, -1, 0.2], [0.1, 0.9, 0.6]];
  let worstReached = 0;
  let worstRay = 0;
  for (const name of names) {
    const initial = await state(name);
    const [root, elbow, end] = initial.world;
    // Model-space bone lengths, as posed now; the parents' uneven scale
    // (at most 1.15 / 0.9) keeps 0.6 of them inside the reach and 2 outside.
    const length = norm(sub(elbow, root)) + norm(sub(end, elbow));
    for (const direction of directions) {
      for (const [factor, expected] of [[0.6, "REACHED"], [2.0, "TOO_FAR"]]) {
        const target = add(root, scale(unit(direction), factor * length));
        await setTarget(name, target);
        const s = await state(name);
        assert.deepEqual(s.sentSettings.target, target, `${name}: the answer is for the target`);
        assert.equal(s.outcome, expected, `${name} ${fmt(target)}: outcome`);
        assert.equal(s.row, expected, `${name}: the outcome table`);
        assert.equal(s.label, expected, `${name}: the label beside the limb`);
        const [r, e, n] = s.world;
        assert.deepEqual(r, root, `${name}: the root joint does not move`);
        const toTarget = sub(target, r);
        const scaleOf = Math.max(norm(target), norm(toTarget));
        // The answer's end (model space) is what three.js composed.
        const answerEnd = [s.answer.end?.x ?? 0, s.answer.end?.y ?? 0, s.answer.end?.z ?? 0];
        assert.ok(norm(sub(n, answerEnd)) <= kRelative * scaleOf,
                  `${name}: three.js end ${fmt(n)} vs answer ${fmt(answerEnd)}`);
        if (expected === "REACHED") {
          const miss = norm(sub(n, target)) / scaleOf;
          worstReached = Math.max(worstReached, miss);
          assert.ok(miss <= kRelative, `${name} ${fmt(target)}: end ${fmt(n)} misses by ${miss}`);
        } else {
          const u = unit(toTarget);
          const off = norm(perpendicular(sub(n, r), u)) / scaleOf;
          worstRay = Math.max(worstRay, off);
          assert.ok(off <= kRelative, `${name} ${fmt(target)}: end ${fmt(n)} off the ray by ${off}`);
          assert.ok(dot(sub(n, r), u) > 0 && norm(sub(n, r)) < norm(toTarget),
                    `${name}: the end is on the ray, short of the target`);
        }
        // The elbow bends toward the pole: in the plane through root, target
        // and pole (planes and sides survive the parents' affine maps), on
        // the pole's side of the root -> target line.
        const u = unit(toTarget);
        const poleSide = unit(perpendicular(sub(s.pole, r), u));
        const normal = cross(u, poleSide);
        const elbowOffset = sub(e, r);
        assert.ok(Math.abs(dot(elbowOffset, normal)) <= kRelative * scaleOf,
                  `${name}: the elbow ${fmt(e)} leaves the pole plane by ${dot(elbowOffset, normal)}`);
        if (expected === "REACHED") {
          assert.ok(dot(elbowOffset, poleSide) > 0, `${name}: the elbow bends away from the pole`);
        }
      }
    }
    await setTarget(name, initial.target);
  }
  console.log(`ok reach: 4 limbs x ${directions.length} directions, REACHED within ` +
              `${worstReached.toExponential(2)} relative, TOO_FAR off the ray by ` +
              `${worstRay.toExponential(2)}`);

  // Reachable target for the checks below: 0.6 of the limb's length along
  // its first direction.
  async function reachableTarget(name, factor = 0.6, direction = directions[0]) {
    const s = await state(name);
    const [root, elbow, end] = s.world;
    const length = norm(sub(elbow, root)) + norm(sub(end, elbow));
    const target = add(root, scale(unit(direction), factor * length));
    await setTarget(name, target);
    return target;
  }

  // --- twist: right-handed about root -> target in root coordinates ---------
  for (const name of names) {
    const target = await reachableTarget(name);
    await setLimb(name, { ...defaults });
    const straight = await state(name);
    await setLimb(name, { ...defaults, twist: 40 });
    const twisted = await state(name);
    assert.equal(twisted.outcome, "REACHED");
    assert.ok(norm(sub(twisted.world[2], target)) <= kRelative * norm(target),
              `${name}: twisted, the end stays on the target`);
    const toRoot = toFrameCoordinates(twisted.sentFrames[0]);
    const u = unit(toRoot(target));  // the root is the origin there
    const a = perpendicular(toRoot(straight.world[1]), u);
    const b = perpendicular(toRoot(twisted.world[1]), u);
    const angle = signedAngle(a, b, u);
    assert.ok(Math.abs(angle - (40 * Math.PI) / 180) <= kAngle,
              `${name}: twist 40 turned the elbow by ${(angle * 180) / Math.PI} degrees`);
    if (name === "leftArm") {
      // A pure mirror: the same turn is left-handed in model space.
      const root = twisted.world[0];
      const um = unit(sub(target, root));
      const am = perpendicular(sub(straight.world[1], root), um);
      const bm = perpendicular(sub(twisted.world[1], root), um);
      assert.ok(Math.abs(signedAngle(am, bm, um) + (40 * Math.PI) / 180) <= kAngle,
                "leftArm: under the mirror the twist is left-handed in model space");
    }
    await setLimb(name, { ...defaults });
  }
  console.log("ok twist: 40 degrees about root -> target in each root's coordinates");

  // --- weight: nlerp from the identity; 0 is the rest pose -------------------
  for (const name of ["rightLeg", "leftArm"]) {
    await reachableTarget(name, 0.5);
    await setLimb(name, { ...defaults, weight: 1 });
    const full = await state(name);
    // local = rest * q  =>  q = conj(rest) * local
    const corrections = full.local.map((q, i) => quatMultiply(quatConjugate(full.rest[i]), q));
    await setLimb(name, { ...defaults, weight: 0.5 });
    const half = await state(name);
    for (let i = 0; i < 2; i++) {
      const q = corrections[i];
      const w = 0.5;
      const blend = [w * q[0], w * q[1], w * q[2], 1 - w + w * q[3]];
      const expected = quatMultiply(half.rest[i], scale4(blend, 1 / norm4(blend)));
      assert.ok(quatDistance(half.local[i], expected) <= 1e-12,
                `${name}: joint ${i} at weight 0.5: ${half.local[i]} vs ${expected}`);
    }
    assert.equal(half.outcome, "REACHED", "outcome of the full-weight solve");
    await setLimb(name, { ...defaults, weight: 0 });
    const none = await state(name);
    const restEnd = [none.sentFrames[2].origin.x ?? 0, none.sentFrames[2].origin.y ?? 0,
                     none.sentFrames[2].origin.z ?? 0];
    assert.ok(norm(sub(none.world[2], restEnd)) <= 1e-12,
              `${name}: weight 0 leaves the end at rest: ${fmt(none.world[2])} vs ${fmt(restEnd)}`);
    await setLimb(name, { ...defaults });
  }
  console.log("ok weight: 0.5 is nlerp(identity, q, 0.5) on root and elbow, 0 the rest pose");

  // --- elbow limits: the bend held at the limit, end on the ray -------------
  for (const name of ["rightArm", "leftLeg"]) {
    const target = await reachableTarget(name, 0.3, directions[2]);
    await setLimb(name, { ...defaults });
    const free = await state(name);
    const toRoot = toFrameCoordinates(free.sentFrames[0]);
    const freeBend = bendOf(...free.world.map(toRoot));
    assert.ok(freeBend > (70 * Math.PI) / 180, `${name}: a deep bend without limits`);
    await setLimb(name, { ...defaults, limits: { min: 0, max: 60 } });
    const held = await state(name);
    assert.equal(held.outcome, "LIMITED");
    const bend = bendOf(...held.world.map(toRoot));
    assert.ok(Math.abs(bend - Math.PI / 3) <= kAngle,
              `${name}: bend ${(bend * 180) / Math.PI} degrees at a 60 degree limit`);
    assert.ok(Math.abs(bend - (held.answer.elbowAngle ?? 0)) <= kAngle, "the answer's bend");
    const r = held.world[0];
    const u = unit(sub(target, r));
    assert.ok(norm(perpendicular(sub(held.world[2], r), u)) <= kRelative * norm(target),
              `${name}: LIMITED puts the end on the root -> target ray`);
    await setLimb(name, { ...defaults });
  }
  console.log("ok limits: LIMITED at 60 degrees of bend, end on the ray");

  // --- soften: short of a target near full reach, on the ray ----------------
  {
    const target = await reachableTarget("rightArm", 0.97);
    await setLimb("rightArm", { ...defaults, soften: 0.5 });
    const soft = await state("rightArm");
    const r = soft.world[0];
    const u = unit(sub(target, r));
    assert.ok((soft.answer.softenDistance ?? 0) > 0, "soften moved the aim");
    assert.ok(norm(perpendicular(sub(soft.world[2], r), u)) <= kRelative * norm(target));
    assert.ok(norm(sub(soft.world[2], r)) < norm(sub(target, r)), "softened: short of the target");
    await setLimb("rightArm", { ...defaults });
    console.log(`ok soften: ${soft.outcome}, ${soft.answer.softenDistance} short, on the ray`);
  }

  // --- end rotation: the end bone's world rotation is the one asked for ------
  for (const name of ["rightArm", "leftArm"]) {
    await reachableTarget(name);
    await setLimb(name, { ...defaults, endRotation: { x: 30, y: -20, z: 60 } });
    const s = await state(name);
    assert.equal(s.outcome, "REACHED");
    const m = s.endMatrixWorld;
    let columns = [[m[0], m[1], m[2]], [m[4], m[5], m[6]], [m[8], m[9], m[10]]].map(unit);
    // Under a mirror the rotation factor is the orthogonal factor negated.
    if (dot(columns[0], cross(columns[1], columns[2])) < 0) columns = columns.map((c) => scale(c, -1));
    const expected = quatMatrix(s.endRotationQuat);
    const error = Math.max(...columns.map((c, i) => norm(sub(c, expected[i]))));
    assert.ok(error <= 1e-9, `${name}: the end's world rotation is off by ${error}`);
    await setLimb(name, { ...defaults });
  }
  await page.selectOption("#limb", "rightLeg");
  assert.ok(await page.isDisabled("#end-on"), "no end rotation under an uneven scale");
  assert.ok(await page.isVisible("#end-note"));
  await page.selectOption("#limb", "rightArm");
  console.log("ok end rotation: the end bones' world rotation (mirrored arm included)");

  // --- the pointer: drag in the plane facing the camera, Shift and wheel in depth
  {
    await reachableTarget("rightArm");
    const before = await state("rightArm");
    const view = await page.evaluate(() => window.rig.cameraDirection());
    const from = await page.evaluate(() => window.rig.handleToClient("rightArm", "target"));
    await page.mouse.move(from.x, from.y);
    await page.mouse.down();
    await page.mouse.move(from.x - 25, from.y - 20, { steps: 6 });
    await page.mouse.up();
    await page.evaluate(() => window.rig.idle());
    const dragged = await state("rightArm");
    const moved = sub(dragged.target, before.target);
    assert.ok(norm(moved) > 0.01, `the drag moved the target: ${fmt(moved)}`);
    assert.ok(Math.abs(dot(moved, view)) <= 1e-9, "the drag stays in the plane facing the camera");
    assert.deepEqual(await page.evaluate(() => window.rig.cameraDirection()), view,
                     "dragging a handle does not orbit");
    assert.deepEqual(dragged.sentSettings.target, dragged.target);
    if (dragged.outcome === "REACHED") {
      assert.ok(norm(sub(dragged.world[2], dragged.target)) <= kRelative);
    }
    // Shift+drag: along the view direction.
    const at = await page.evaluate(() => window.rig.handleToClient("rightArm", "target"));
    await page.mouse.move(at.x, at.y);
    await page.keyboard.down("Shift");
    await page.mouse.down();
    await page.mouse.move(at.x, at.y + 20, { steps: 4 });
    await page.mouse.up();
    await page.keyboard.up("Shift");
    const deep = await state("rightArm");
    const depth = sub(deep.target, dragged.target);
    assert.ok(norm(depth) > 0.05 && norm(cross(unit(depth), view)) <= 1e-9,
              `Shift+drag moves along the view: ${fmt(depth)}`);
    // The wheel over the handle: along the view, 0.03 a notch.
    const over = await page.evaluate(() => window.rig.handleToClient("rightArm", "target"));
    await page.mouse.move(over.x, over.y);
    await page.mouse.wheel(0, 100);
    await page.evaluate(() => window.rig.idle());
    const wheeled = await state("rightArm");
    const notch = sub(wheeled.target, deep.target);
    assert.ok(Math.abs(dot(notch, view) - 0.03) <= 1e-9 && norm(cross(notch, view)) <= 1e-9,
              `the wheel moves the handle along the view: ${fmt(notch)}`);
    // Orbiting (a drag off the handles) turns the camera.
    await page.mouse.move(150, 700);
    await page.mouse.down();
    await page.mouse.move(250, 690, { steps: 5 });
    await page.mouse.up();
    const turned = await page.evaluate(() => window.rig.cameraDirection());
    assert.ok(norm(sub(turned, view)) > 0.05, "a drag off the handles orbits the camera");
    await page.evaluate(() => window.rig.idle());
    console.log(`ok pointer: drag ${fmt(moved)} in the camera plane, Shift ${fmt(depth)}, ` +
                `wheel ${fmt(notch)}, orbit`);
  }

  // --- at most one request in flight, the latest state wins -----------------
  {
    await page.evaluate(() => { window.rig.stats.maxInFlight = 0; });
    const sentBefore = await page.evaluate(() => window.rig.stats.sent);
    const root = (await state("leftArm")).world[0];
    const last = await page.evaluate(async (root) => {
      let p = null;
      for (let i = 0; i < 40; i++) {
        p = { x: root[0] + 0.1 + 0.005 * i, y: root[1] - 0.2, z: root[2] + 0.2 };
        window.rig.setTarget("leftArm", p);
        await new Promise((resolve) => setTimeout(resolve, 2));
      }
      await window.rig.idle();
      return [p.x, p.y, p.z];
    }, root);
    const stats = await page.evaluate(() => window.rig.stats);
    assert.equal(stats.maxInFlight, 1, `at most one request in flight: ${JSON.stringify(stats)}`);
    const s = await state("leftArm");
    assert.deepEqual(s.sentSettings.target, last, "the last answer is for the latest target");
    assert.ok(norm(sub(s.world[2], last)) <= kRelative);
    console.log(`ok coalescing: ${stats.sent - sentBefore} requests for 40 moves, max in flight 1`);
  }

  // --- a refused request: the gateway's message, the page still works -------
  {
    await reachableTarget("rightArm");
    const before = await state("rightArm");
    await page.selectOption("#limb", "rightArm");
    await page.fill("#limit-min", "100");
    await page.fill("#limit-max", "50");
    await page.check("#limits-on");
    await page.evaluate(() => window.rig.idle());
    await page.waitForFunction(() => !document.getElementById("error").hidden);
    const message = await page.textContent("#error");
    assert.match(message, /^400 INVALID_ARGUMENT: .*elbow_limits/, `the message: ${message}`);
    const during = await state("rightArm");
    assert.deepEqual(during.world, before.world, "the pose stays as it was");
    await page.screenshot({ path: join(ARTIFACTS, "rig_error.png") });
    await page.uncheck("#limits-on");
    await page.evaluate(() => window.rig.idle());
    assert.ok(await page.isHidden("#error"), "the message goes with the next answer");
    console.log(`ok error: ${message}`);
  }

  assert.deepEqual(pageErrors, [], "no script errors on the page");

  // And back to the planar page.
  await page.click("a[href='index.html']");
  assert.equal(await page.title(), "ikd playground: two-bone IK");
} catch (error) {
  failed = true;
  console.error(`FAIL: ${error.stack || error}`);
} finally {
  await browser.close();
  ikd.child.kill("SIGTERM");
}
process.exit(failed ? 1 : 0);

function scale4(q, s) {
  return q.map((v) => v * s);
}
