// ikd playground: the limb follows the pointer. Each pointer move becomes a
// POST /v1/solve (protobuf canonical JSON of ik.v1.SolveRequest) to the ikd
// that served this page; at most one request is in flight, and the latest
// target that arrived meanwhile is sent when the answer comes back.
//
// For tests and scripts the page exposes its state in the DOM:
//   #readout  data-outcome, data-target-x/-y (the solved target),
//             data-end-x/-y (the drawn end effector), data-miss,
//             data-shoulder-deg, data-elbow-deg, data-busy ("true" while a
//             request is in flight or pending), data-solves (answers drawn)
//   #badge    text and data-outcome
//   #end      data-x/-y (world units, as drawn)
// and window.playground = {worldToClient(x, y), solveAt(x, y), stats}.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const svg = $("stage");
  const world = $("world");
  const readout = $("readout");
  const badge = $("badge");

  const stats = { sent: 0, answered: 0, inFlight: 0, maxInFlight: 0 };
  let inFlight = false;
  let pending = null;       // latest target not yet sent
  let lastTarget = null;    // last target sent (re-solved when controls change)
  let waiters = [];         // resolved when the queue is idle
  let replaying = false;

  // --- controls -> request ------------------------------------------------
  const number = (id) => Number($(id).value);
  const rad = (deg) => (deg * Math.PI) / 180;
  const deg = (r) => (r * 180) / Math.PI;

  function limb() {
    return {
      root: { x: 0, y: 0 },
      upperLength: number("upper-length"),
      lowerLength: number("lower-length"),
    };
  }

  function buildRequest(target) {
    const referenceRad = rad(number("reference-deg"));
    const request = {
      limb: limb(),
      target: { x: target.x, y: target.y },
      bend: $("bend").value,
      referenceDirection: { x: Math.cos(referenceRad), y: Math.sin(referenceRad) },
    };
    // Reach shaping: sent only when switched on, so a server without them
    // answers exactly as before.
    if ($("limits-on").checked) {
      request.limits = {
        shoulderMin: rad(number("shoulder-min")),
        shoulderMax: rad(number("shoulder-max")),
        elbowMin: rad(number("elbow-min")),
        elbowMax: rad(number("elbow-max")),
      };
    }
    if ($("stretch-on").checked) {
      request.stretch = { enabled: true, maxRatio: number("stretch-max") };
    }
    const soften = number("soften");
    if (soften > 0) request.soften = soften;
    return request;
  }

  // --- the coalescing request queue ---------------------------------------
  function solveAt(x, y) {
    pending = { x, y };
    readout.dataset.busy = "true";
    if (!inFlight) sendNext();
    return idle();
  }

  function idle() {
    if (!inFlight && pending === null) return Promise.resolve();
    return new Promise((resolve) => waiters.push(resolve));
  }

  async function sendNext() {
    if (pending === null) {
      readout.dataset.busy = "false";
      const done = waiters;
      waiters = [];
      done.forEach((resolve) => resolve());
      return;
    }
    const target = pending;
    pending = null;
    lastTarget = target;
    inFlight = true;
    stats.sent++;
    stats.inFlight++;
    stats.maxInFlight = Math.max(stats.maxInFlight, stats.inFlight);
    try {
      const response = await fetch("v1/solve", {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify(buildRequest(target)),
      });
      const body = await response.json();
      if (response.ok) {
        draw(target, body);
      } else {
        showError(target, `${response.status} ${body.code}: ${body.message}`);
      }
    } catch (error) {
      showError(target, `request failed: ${error}`);
    }
    stats.inFlight--;
    stats.answered++;
    inFlight = false;
    sendNext();
  }

  // --- drawing --------------------------------------------------------------
  function setLine(id, a, b) {
    const line = $(id);
    line.setAttribute("x1", a.x);
    line.setAttribute("y1", a.y);
    line.setAttribute("x2", b.x);
    line.setAttribute("y2", b.y);
  }

  function setCircle(id, p) {
    $(id).setAttribute("cx", p.x);
    $(id).setAttribute("cy", p.y);
  }

  const vec = (v) => ({ x: (v && v.x) || 0, y: (v && v.y) || 0 });

  function drawAnnulus() {
    const upper = number("upper-length");
    const lower = number("lower-length");
    let outer = upper + lower;
    if ($("stretch-on").checked) outer *= Math.max(1, number("stretch-max"));
    const inner = Math.abs(upper - lower);
    const circle = (r) =>
      `M ${r} 0 A ${r} ${r} 0 1 0 ${-r} 0 A ${r} ${r} 0 1 0 ${r} 0 Z`;
    $("annulus").setAttribute("d", circle(outer) + (inner > 0 ? " " + circle(inner) : ""));
    const referenceRad = rad(number("reference-deg"));
    const length = Math.max(inner, 40);
    setLine("reference", { x: 0, y: 0 },
            { x: length * Math.cos(referenceRad), y: length * Math.sin(referenceRad) });
    $("reference-out").textContent = `${number("reference-deg")}°`;
    $("soften-out").textContent = number("soften").toFixed(2);
  }

  function showTarget(target) {
    $("target").setAttribute("transform", `translate(${target.x} ${target.y})`);
    $("target").setAttribute("visibility", "visible");
  }

  function draw(target, answer) {
    const pose = answer.pose || {};
    const elbow = vec(pose.elbow);
    const end = vec(pose.end);
    const root = { x: 0, y: 0 };
    setLine("upper", root, elbow);
    setLine("lower", elbow, end);
    setCircle("elbow", elbow);
    setCircle("end", end);
    $("end").dataset.x = end.x;
    $("end").dataset.y = end.y;
    showTarget(target);

    const miss = answer.missDistance || 0;
    const missLine = $("miss-line");
    if (miss > 1e-9) {
      setLine("miss-line", end, target);
      missLine.setAttribute("visibility", "visible");
    } else {
      missLine.setAttribute("visibility", "hidden");
    }

    const ghost = $("ghost");
    if (answer.otherPose && $("ghost-on").checked) {
      const ghostElbow = vec(answer.otherPose.elbow);
      const ghostEnd = vec(answer.otherPose.end);
      setLine("ghost-upper", root, ghostElbow);
      setLine("ghost-lower", ghostElbow, ghostEnd);
      setCircle("ghost-elbow", ghostElbow);
      ghost.setAttribute("visibility", "visible");
    } else {
      ghost.setAttribute("visibility", "hidden");
    }

    const outcome = answer.outcome || "OUTCOME_UNSPECIFIED";
    badge.textContent = outcome;
    badge.dataset.outcome = outcome;
    const shoulderDeg = deg(pose.shoulderAngle || 0);
    const elbowDeg = deg(pose.elbowAngle || 0);
    $("target-text").textContent = `(${target.x.toFixed(1)}, ${target.y.toFixed(1)})`;
    $("end-text").textContent = `(${end.x.toFixed(2)}, ${end.y.toFixed(2)})`;
    $("miss").textContent = miss.toPrecision(4);
    $("shoulder-deg").textContent = `${shoulderDeg.toFixed(2)}°`;
    $("elbow-deg").textContent = `${elbowDeg.toFixed(2)}°`;
    $("stretch-factor").textContent = (answer.stretchFactor || 1).toFixed(3);
    $("soften-distance").textContent = (answer.softenDistance || 0).toPrecision(4);
    $("error").hidden = true;
    Object.assign(readout.dataset, {
      outcome,
      targetX: target.x,
      targetY: target.y,
      endX: end.x,
      endY: end.y,
      miss,
      shoulderDeg,
      elbowDeg,
      solves: Number(readout.dataset.solves || 0) + 1,
    });
  }

  function showError(target, message) {
    showTarget(target);
    badge.textContent = "ERROR";
    badge.dataset.outcome = "ERROR";
    readout.dataset.outcome = "ERROR";
    $("error").textContent = message;
    $("error").hidden = false;
  }

  // --- pointer ----------------------------------------------------------------
  function clientToWorld(clientX, clientY) {
    const point = svg.createSVGPoint();
    point.x = clientX;
    point.y = clientY;
    const p = point.matrixTransform(world.getScreenCTM().inverse());
    // Whole tenths: short requests, and the same target a test reads back.
    return { x: Math.round(p.x * 10) / 10, y: Math.round(p.y * 10) / 10 };
  }

  function worldToClient(x, y) {
    const point = svg.createSVGPoint();
    point.x = x;
    point.y = y;
    const p = point.matrixTransform(world.getScreenCTM());
    return { x: p.x, y: p.y };
  }

  svg.addEventListener("pointermove", (event) => {
    if (replaying) return;
    const target = clientToWorld(event.clientX, event.clientY);
    solveAt(target.x, target.y);
  });

  // Controls re-solve the last target.
  for (const element of document.querySelectorAll("#panel input, #panel select")) {
    element.addEventListener("input", () => {
      drawAnnulus();
      if (lastTarget !== null) solveAt(lastTarget.x, lastTarget.y);
    });
  }

  // --- the tutorial replay ----------------------------------------------------
  // The classic tutorial's triangle (upper 104, lower 185, target at distance
  // 225), out past the reach of 289, back in, then along a line that passes
  // 10 units from the root through the too-close zone (|104 - 185| = 81),
  // where a law-of-cosines limb without ikd's rule flips its bend.
  const tutorialPath = [
    { x: 225, y: 0, hold: 800, caption: "the tutorial's triangle: 104, 185, target at 225" },
    { x: 180, y: 135, hold: 0, caption: "reaching around" },
    { x: 260, y: 230, hold: 500, caption: "out of reach (347 > 289): straight at the target" },
    { x: 330, y: 0, hold: 300, caption: "along the edge, still out of reach" },
    { x: 225, y: 0, hold: 300, caption: "back to the triangle" },
    { x: 150, y: 40, hold: 0, caption: "heading for the root" },
    { x: -150, y: -20, hold: 500,
      caption: "through the too-close zone (< 81): folded, the bend keeps its sign" },
    { x: -225, y: 60, hold: 300, caption: "out the other side, same bend" },
    { x: 225, y: 0, hold: 0, caption: "home" },
  ];
  const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

  async function replayTutorial() {
    if (replaying) return;
    replaying = true;
    $("replay").disabled = true;
    $("upper-length").value = 104;
    $("lower-length").value = 185;
    $("reference-deg").value = 0;
    drawAnnulus();
    let from = tutorialPath[0];
    $("replay-caption").textContent = from.caption;
    await solveAt(from.x, from.y);
    await sleep(from.hold);
    for (const to of tutorialPath.slice(1)) {
      $("replay-caption").textContent = to.caption;
      const steps = Math.max(1, Math.ceil(Math.hypot(to.x - from.x, to.y - from.y) / 5));
      for (let i = 1; i <= steps; i++) {
        const t = i / steps;
        await solveAt(from.x + (to.x - from.x) * t, from.y + (to.y - from.y) * t);
        await sleep(15);
      }
      await sleep(to.hold);
      from = to;
    }
    $("replay-caption").textContent = "";
    $("replay").disabled = false;
    replaying = false;
  }
  $("replay").addEventListener("click", replayTutorial);

  drawAnnulus();
  window.playground = { worldToClient, solveAt, idle, replayTutorial, stats };
})();
