// ikd rig playground: a three.js skeleton whose four limbs are posed by ikd.
//
// The rig is made of THREE.Bone objects: hips, spine, chest, head, and four
// limbs, each a root -> elbow -> end chain with a hinge axis in the elbow's
// space. The right side is authored once and the left side is the same
// limb under a parent scaled by -1 in x (a mirror, as rigs are often built);
// the legs hang from parents with a non-uniform scale. Nothing here does IK:
// whenever a handle or a control changes, the next animation frame resets
// the limbs to their rest pose, reads each joint's matrixWorld (columns ->
// ik.v1.Frame3 xAxis, yAxis, zAxis, origin) and sends ONE
// POST /v1/solve_joints:batch with the four chains (protobuf canonical JSON
// of ik.v1.SolveJointsBatchRequest). Each answer is applied as the API says,
// M' = M * R(q), which for these bones (uniform local scale) is
// local' = local * q: bone.quaternion.multiply(q) for root, elbow and end.
// At most one request is in flight; changes made meanwhile are sent (as one
// request, the latest state) when the answer has arrived.
//
// For tests and scripts the page exposes window.rig:
//   limbNames, stats {sent, answered, errors, inFlight, maxInFlight},
//   idle()                      resolves when nothing is in flight or due,
//   set(name, settings)         twist, weight, soften (numbers, degrees for
//                               angles), limits {min, max} or null,
//                               endRotation {x, y, z} (Euler XYZ degrees) or
//                               null; returns idle(),
//   setTarget(name, p), setPole(name, p)   model-space points; idle(),
//   state(name)                 the limb as three.js has it (see below),
//   handleToClient(name, kind)  a handle's position in client pixels,
//   cameraDirection()           the camera's unit view direction,
//   drawn                       whether WebGL draws the rig,
// and the DOM: #readout data-busy / data-solves, a row per limb in
// #outcomes with data-outcome, #error with the gateway's message.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const rad = (deg) => (deg * Math.PI) / 180;
  const deg = (r) => (r * 180) / Math.PI;

  // --- the rig -------------------------------------------------------------
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf6f7f9);

  function addBone(name, parent, position, { scale, rotation } = {}) {
    const bone = new THREE.Bone();
    bone.name = name;
    bone.position.set(...position);
    if (scale) bone.scale.set(...scale);
    if (rotation) bone.quaternion.setFromEuler(new THREE.Euler(...rotation));
    parent.add(bone);
    return bone;
  }

  const hips = addBone("hips", scene, [0, 1.0, 0]);
  const spine = addBone("spine", hips, [0, 0.1, 0]);
  const chest = addBone("chest", spine, [0, 0.35, 0]);
  const neck = addBone("neck", chest, [0, 0.16, 0]);

  // Limb specifications, authored for the right side (outward is -x; the
  // character faces +z). The hinge is in the elbow's space; its sign picks
  // the bend: by the API's rule a positive turn about it opens the elbow, so
  // +x lets the forearm come forward and -x lets the shin go back.
  const ARM = {
    upper: 0.28, lower: 0.26, hinge: [1, 0, 0], endLength: 0.09,
    rootOffset: [-0.05, 0, 0], rootRest: [0, 0, -0.15], elbowRest: [-0.25, 0, 0],
  };
  const LEG = {
    upper: 0.45, lower: 0.45, hinge: [-1, 0, 0], endLength: 0.12,
    rootOffset: [0, 0, 0], rootRest: [0, 0, -0.04], elbowRest: [0.2, 0, 0],
  };
  // The parents' scales: a mirror on the left, an uneven scale on the legs.
  const LEG_SCALE = [1.15, 0.9, 1];
  const limbSpecs = [
    { name: "rightArm", label: "right arm", parent: chest, spec: ARM,
      mount: [-0.17, 0.1, 0], scale: [1, 1, 1], color: 0x2563eb,
      target: [-0.34, 1.22, 0.34], pole: [-0.7, 1.3, -0.7] },
    { name: "leftArm", label: "left arm", parent: chest, spec: ARM,
      mount: [0.17, 0.1, 0], scale: [-1, 1, 1], color: 0x7c3aed,
      target: [0.45, 1.62, 0.2], pole: [0.8, 1.2, -0.6] },
    { name: "rightLeg", label: "right leg", parent: hips, spec: LEG,
      mount: [-0.1, -0.05, 0], scale: LEG_SCALE, color: 0x059669,
      target: [-0.16, 0.3, 0.3], pole: [-0.2, 0.7, 1.2] },
    { name: "leftLeg", label: "left leg", parent: hips, spec: LEG,
      mount: [0.1, -0.05, 0], scale: [-LEG_SCALE[0], LEG_SCALE[1], LEG_SCALE[2]],
      color: 0xd97706, target: [0.14, 0.1, -0.08], pole: [0.2, 0.7, 1.2] },
  ];

  const defaultSettings = (spec) => ({
    target: new THREE.Vector3(...spec.target),
    pole: new THREE.Vector3(...spec.pole),
    twist: 0, weight: 1, soften: 0,
    limits: null,        // {min, max} in degrees of bend, or null
    endRotation: null,   // {x, y, z} Euler XYZ degrees (model space), or null
  });

  const limbs = new Map();
  for (const s of limbSpecs) {
    const mount = addBone(`${s.name}Mount`, s.parent, s.mount, { scale: s.scale });
    const root = addBone(`${s.name}Root`, mount, s.spec.rootOffset, { rotation: s.spec.rootRest });
    const elbow = addBone(`${s.name}Elbow`, root, [0, -s.spec.upper, 0],
                          { rotation: s.spec.elbowRest });
    const end = addBone(`${s.name}End`, elbow, [0, -s.spec.lower, 0]);
    const joints = [root, elbow, end];
    limbs.set(s.name, {
      ...s,
      mountBone: mount,
      joints,
      rest: joints.map((j) => j.quaternion.clone()),
      hinge: new THREE.Vector3(...s.spec.hinge),
      // end_rotation needs the end joint's frame to be a rotation times a
      // uniform scale: true under a mirror, false under an uneven scale.
      endRotationAllowed: Math.abs(Math.abs(s.scale[0]) - s.scale[1]) < 1e-12 &&
                          Math.abs(s.scale[1] - s.scale[2]) < 1e-12,
      settings: defaultSettings(s),
      answer: null,       // the last SolveJointsResponse applied
      sentFrames: null,   // the frames of the request that answer is for
      sentSettings: null,
    });
  }
  const limbNames = [...limbs.keys()];

  function setRestPose() {
    for (const limb of limbs.values()) {
      limb.joints.forEach((joint, i) => joint.quaternion.copy(limb.rest[i]));
    }
    scene.updateMatrixWorld(true);
  }

  // --- request and answer ----------------------------------------------------
  const vec = (v) => ({ x: v.x, y: v.y, z: v.z });
  // matrixWorld is column-major: elements 0-2, 4-6, 8-10 are the columns of
  // the linear part (what x, y, z map to), 12-14 the origin.
  function frameOf(bone) {
    const e = bone.matrixWorld.elements;
    return {
      xAxis: { x: e[0], y: e[1], z: e[2] },
      yAxis: { x: e[4], y: e[5], z: e[6] },
      zAxis: { x: e[8], y: e[9], z: e[10] },
      origin: { x: e[12], y: e[13], z: e[14] },
    };
  }

  function endRotationQuat(euler) {
    return new THREE.Quaternion().setFromEuler(
        new THREE.Euler(rad(euler.x), rad(euler.y), rad(euler.z), "XYZ"));
  }

  function chainRequest(limb) {
    const s = limb.settings;
    const [root, elbow, end] = limb.joints;
    const chain = {
      rootJoint: frameOf(root),
      elbowJoint: frameOf(elbow),
      endJoint: frameOf(end),
      target: vec(s.target),
      pole: vec(s.pole),
      elbowAxis: vec(limb.hinge),
      twistAngle: rad(s.twist),
      weight: s.weight,
    };
    if (s.soften > 0) chain.soften = s.soften;
    if (s.limits) chain.elbowLimits = { minAngle: rad(s.limits.min), maxAngle: rad(s.limits.max) };
    if (s.endRotation) chain.endRotation = vec4(endRotationQuat(s.endRotation));
    return chain;
  }
  const vec4 = (q) => ({ x: q.x, y: q.y, z: q.z, w: q.w });

  // Canonical JSON leaves zero fields out, w included: a half turn is {"x": 1}.
  const quatOf = (q) => (q ? new THREE.Quaternion(q.x || 0, q.y || 0, q.z || 0, q.w || 0)
                           : new THREE.Quaternion());

  // The rest pose, then each limb's last answer: local' = local * q.
  function applyAnswers() {
    for (const limb of limbs.values()) {
      limb.joints.forEach((joint, i) => joint.quaternion.copy(limb.rest[i]));
      const a = limb.answer;
      if (!a) continue;
      limb.joints[0].quaternion.multiply(quatOf(a.rootCorrection));
      limb.joints[1].quaternion.multiply(quatOf(a.elbowCorrection));
      limb.joints[2].quaternion.multiply(quatOf(a.endCorrection));
    }
    scene.updateMatrixWorld(true);
  }

  // --- the request queue: one in flight, the latest state wins ---------------
  const readout = $("readout");
  const stats = { sent: 0, answered: 0, errors: 0, inFlight: 0, maxInFlight: 0 };
  let dirty = true;   // the state changed since the last request was built
  let inFlight = false;
  let waiters = [];
  readout.dataset.busy = "true";  // the first request is due

  function markDirty() {
    dirty = true;
    readout.dataset.busy = "true";
  }

  function idle() {
    if (!inFlight && !dirty) return Promise.resolve();
    return new Promise((resolve) => waiters.push(resolve));
  }

  function settleWaiters() {
    if (inFlight || dirty) return;
    readout.dataset.busy = "false";
    const done = waiters;
    waiters = [];
    done.forEach((resolve) => resolve());
  }

  const cloneSettings = (s) => ({
    ...s, target: s.target.clone(), pole: s.pole.clone(),
    limits: s.limits && { ...s.limits }, endRotation: s.endRotation && { ...s.endRotation },
  });

  async function sendNext() {
    dirty = false;
    inFlight = true;
    // The frames of the animated (here: rest) pose, then back to the pose on
    // screen until the answer arrives.
    setRestPose();
    const sent = limbNames.map((name) => {
      const limb = limbs.get(name);
      return { limb, chain: chainRequest(limb), settings: cloneSettings(limb.settings) };
    });
    applyAnswers();
    stats.sent++;
    stats.inFlight++;
    stats.maxInFlight = Math.max(stats.maxInFlight, stats.inFlight);
    try {
      const response = await fetch("v1/solve_joints:batch", {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify({ chains: sent.map((s) => s.chain) }),
      });
      const text = await response.text();
      let body = null;
      try { body = JSON.parse(text); } catch (_) { /* reported below */ }
      const chains = body && Array.isArray(body.chains) ? body.chains : null;
      if (response.ok && chains && chains.length === sent.length) {
        sent.forEach((s, i) => {
          s.limb.answer = chains[i];
          s.limb.sentFrames = [s.chain.rootJoint, s.chain.elbowJoint, s.chain.endJoint];
          s.limb.sentSettings = s.settings;
        });
        applyAnswers();
        showOutcomes();
        $("error").hidden = true;
        readout.dataset.solves = Number(readout.dataset.solves) + 1;
      } else if (body && body.code) {
        showError(`${response.status} ${body.code}: ${body.message}`);
      } else {
        showError(`${response.status}: unexpected answer ${text.slice(0, 200)}`);
      }
    } catch (error) {
      showError(`request failed: ${error}`);
    }
    stats.inFlight--;
    stats.answered++;
    inFlight = false;
    settleWaiters();
  }

  function showError(message) {
    stats.errors++;
    $("error").textContent = message;
    $("error").hidden = false;
    readout.dataset.error = message;
  }

  // --- the outcome table and the labels beside the limbs -------------------
  const rows = new Map();
  const labels = new Map();
  for (const limb of limbs.values()) {
    const row = document.createElement("tr");
    row.id = `row-${limb.name}`;
    row.innerHTML = `<td>${limb.label}</td><td><span class="badge">-</span></td>` +
                    "<td class=\"num\">-</td><td class=\"num\">-</td>";
    document.querySelector("#outcomes tbody").append(row);
    rows.set(limb.name, row);
    const label = document.createElement("span");
    label.className = "badge limb-label";
    label.id = `label-${limb.name}`;
    label.textContent = "…";
    $("labels").append(label);
    labels.set(limb.name, label);
  }

  function showOutcomes() {
    for (const limb of limbs.values()) {
      const a = limb.answer || {};
      const outcome = a.outcome || "OUTCOME_UNSPECIFIED";
      const row = rows.get(limb.name);
      row.dataset.outcome = outcome;
      const badge = row.querySelector(".badge");
      badge.textContent = outcome;
      badge.dataset.outcome = outcome;
      row.cells[2].textContent = (a.missDistance || 0).toExponential(1);
      row.cells[3].textContent = `${deg(a.elbowAngle || 0).toFixed(1)}°`;
      const label = labels.get(limb.name);
      label.textContent = outcome;
      label.dataset.outcome = outcome;
    }
  }

  // --- drawing ---------------------------------------------------------------
  const canvas = $("canvas");
  const view = $("view");
  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 50);
  camera.position.set(1.6, 1.7, 2.9);
  let renderer = null;
  try {
    renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
  } catch (error) {
    // The rig is still solved and posed; only the picture is missing.
    showError(`WebGL is not available (${error.message}): the limbs are solved but not drawn`);
  }
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.target.set(0, 1.0, 0);
  controls.update();

  scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 0.9));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(2, 4, 3);
  scene.add(sun);
  const grid = new THREE.GridHelper(4, 20, 0x9ca3af, 0xd1d5db);
  scene.add(grid);

  const boneMaterial = new THREE.MeshLambertMaterial({ color: 0x374151 });
  const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 12);
  // A segment drawn between two joints' world positions (display only).
  function segment(radius, material) {
    const mesh = new THREE.Mesh(unitCylinder, material);
    mesh.userData.radius = radius;
    scene.add(mesh);
    return mesh;
  }
  const up = new THREE.Vector3(0, 1, 0);
  function placeSegment(mesh, a, b) {
    const d = new THREE.Vector3().subVectors(b, a);
    const length = d.length();
    mesh.position.copy(a).addScaledVector(d, 0.5);
    mesh.scale.set(mesh.userData.radius, Math.max(length, 1e-6), mesh.userData.radius);
    if (length > 0) mesh.quaternion.setFromUnitVectors(up, d.divideScalar(length));
  }
  const jointGeometry = new THREE.SphereGeometry(1, 16, 12);
  function jointBall(radius, material) {
    const mesh = new THREE.Mesh(jointGeometry, material);
    mesh.scale.setScalar(radius);
    scene.add(mesh);
    return mesh;
  }

  const torso = [segment(0.05, boneMaterial), segment(0.07, boneMaterial),
                 segment(0.035, boneMaterial)];
  const head = jointBall(0.1, new THREE.MeshLambertMaterial({ color: 0xe5e7eb }));
  const shoulders = segment(0.03, boneMaterial);
  const pelvis = segment(0.04, boneMaterial);

  const handleGeometry = { target: new THREE.SphereGeometry(0.045, 20, 14),
                           pole: new THREE.BoxGeometry(0.06, 0.06, 0.06) };
  const pickable = [];
  for (const limb of limbs.values()) {
    const material = new THREE.MeshLambertMaterial({ color: limb.color });
    limb.draw = {
      upper: segment(0.028, material),
      lower: segment(0.024, material),
      joints: limb.joints.map(() => jointBall(0.035, boneMaterial)),
      poleLine: new THREE.Line(new THREE.BufferGeometry().setFromPoints([up, up]),
                               new THREE.LineDashedMaterial({ color: limb.color, dashSize: 0.03,
                                                              gapSize: 0.02 })),
      missLine: new THREE.Line(new THREE.BufferGeometry().setFromPoints([up, up]),
                               new THREE.LineBasicMaterial({ color: 0xdc2626 })),
    };
    scene.add(limb.draw.poleLine, limb.draw.missLine);
    // The hand or foot: a child of the end bone, so it shows the end's
    // rotation (and its parents' scale) as three.js composes it.
    const tip = new THREE.Mesh(new THREE.BoxGeometry(0.05, limb.spec.endLength, 0.03), material);
    tip.position.set(0, -limb.spec.endLength / 2, 0);
    limb.joints[2].add(tip);
    for (const kind of ["target", "pole"]) {
      const handle = new THREE.Mesh(handleGeometry[kind], new THREE.MeshLambertMaterial({
        color: limb.color, transparent: kind === "pole", opacity: kind === "pole" ? 0.7 : 1 }));
      handle.userData = { limb: limb.name, kind };
      scene.add(handle);
      pickable.push(handle);
      limb.draw[kind] = handle;
    }
  }

  const worldOf = (object) => new THREE.Vector3().setFromMatrixPosition(object.matrixWorld);

  function updateDrawing() {
    const p = [hips, spine, chest, neck].map(worldOf);
    placeSegment(torso[0], p[0], p[1]);
    placeSegment(torso[1], p[1], p[2]);
    placeSegment(torso[2], p[2], p[3]);
    head.position.copy(p[3]).add(new THREE.Vector3(0, 0.1, 0));
    const mounts = [...limbs.values()].map((limb) => worldOf(limb.joints[0]));
    placeSegment(shoulders, mounts[0], mounts[1]);
    placeSegment(pelvis, mounts[2], mounts[3]);
    for (const limb of limbs.values()) {
      const [root, elbow, end] = limb.joints.map(worldOf);
      placeSegment(limb.draw.upper, root, elbow);
      placeSegment(limb.draw.lower, elbow, end);
      [root, elbow, end].forEach((q, i) => limb.draw.joints[i].position.copy(q));
      limb.draw.target.position.copy(limb.settings.target);
      limb.draw.pole.position.copy(limb.settings.pole);
      limb.draw.poleLine.geometry.setFromPoints([elbow, limb.settings.pole]);
      limb.draw.poleLine.computeLineDistances();
      limb.draw.missLine.geometry.setFromPoints([end, limb.settings.target]);
      // The label beside the limb: at its end, projected to the view.
      const label = labels.get(limb.name);
      const projected = end.clone().project(camera);
      label.style.left = `${((projected.x + 1) / 2) * view.clientWidth + 14}px`;
      label.style.top = `${((1 - projected.y) / 2) * view.clientHeight - 10}px`;
      label.hidden = projected.z > 1;
    }
  }

  function resize() {
    const width = view.clientWidth;
    const height = view.clientHeight;
    camera.aspect = width / Math.max(height, 1);
    camera.updateProjectionMatrix();
    if (renderer) renderer.setSize(width, height, false);
  }
  window.addEventListener("resize", resize);

  // Every animation frame: at most one request, when something changed and
  // nothing is in flight; then draw.
  function frame() {
    if (dirty && !inFlight) sendNext();
    updateDrawing();
    if (renderer) renderer.render(scene, camera);
    requestAnimationFrame(frame);
  }

  // --- handles: drag in the plane facing the camera, depth by Shift or wheel
  const raycaster = new THREE.Raycaster();
  const ndc = new THREE.Vector2();
  let drag = null;

  function handleAt(event) {
    const rect = canvas.getBoundingClientRect();
    ndc.set(((event.clientX - rect.left) / rect.width) * 2 - 1,
            -((event.clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const hit = raycaster.intersectObjects(pickable)[0];
    return hit ? hit.object : null;
  }

  function handlePoint(handle) {
    return limbs.get(handle.userData.limb).settings[handle.userData.kind];
  }

  const cameraDirection = () => camera.getWorldDirection(new THREE.Vector3());

  // Moves a handle along the view direction (toward the camera for < 0).
  function moveInDepth(handle, amount) {
    handlePoint(handle).addScaledVector(cameraDirection(), amount);
    markDirty();
  }

  canvas.addEventListener("pointerdown", (event) => {
    const handle = handleAt(event);
    if (!handle) return;
    // Before OrbitControls sees the mouse: dragging a handle is not orbiting.
    controls.enabled = false;
    canvas.setPointerCapture(event.pointerId);
    selectLimb(handle.userData.limb);
    const normal = cameraDirection();
    drag = {
      handle,
      plane: new THREE.Plane().setFromNormalAndCoplanarPoint(normal, handlePoint(handle)),
      // Where on the handle it was grabbed, so it does not jump.
      offset: null,
      lastY: event.clientY,
    };
    const rect = canvas.getBoundingClientRect();
    ndc.set(((event.clientX - rect.left) / rect.width) * 2 - 1,
            -((event.clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const grab = raycaster.ray.intersectPlane(drag.plane, new THREE.Vector3());
    drag.offset = grab ? handlePoint(handle).clone().sub(grab) : new THREE.Vector3();
  });

  canvas.addEventListener("pointermove", (event) => {
    if (!drag) return;
    if (event.shiftKey) {
      moveInDepth(drag.handle, (event.clientY - drag.lastY) * 0.005);
      drag.plane.setFromNormalAndCoplanarPoint(cameraDirection(), handlePoint(drag.handle));
    } else {
      const rect = canvas.getBoundingClientRect();
      ndc.set(((event.clientX - rect.left) / rect.width) * 2 - 1,
              -((event.clientY - rect.top) / rect.height) * 2 + 1);
      raycaster.setFromCamera(ndc, camera);
      const point = raycaster.ray.intersectPlane(drag.plane, new THREE.Vector3());
      if (point) {
        handlePoint(drag.handle).copy(point.add(drag.offset));
        markDirty();
      }
    }
    drag.lastY = event.clientY;
  });

  const endDrag = () => {
    drag = null;
    controls.enabled = true;
  };
  canvas.addEventListener("pointerup", endDrag);
  canvas.addEventListener("pointercancel", endDrag);

  // The wheel over a handle (or while dragging one) moves it in depth; over
  // anything else OrbitControls zooms. Capture on the parent runs first.
  view.addEventListener("wheel", (event) => {
    const handle = drag ? drag.handle : handleAt(event);
    if (!handle) return;
    event.preventDefault();
    event.stopPropagation();
    moveInDepth(handle, Math.sign(event.deltaY) * 0.03);
  }, { capture: true, passive: false });

  // --- the per-limb controls ---------------------------------------------------
  let selected = limbNames[0];
  const numberOf = (id) => Number($(id).value);

  function loadControls() {
    const limb = limbs.get(selected);
    const s = limb.settings;
    $("limb").value = selected;
    $("twist").value = s.twist;
    $("weight").value = s.weight;
    $("soften").value = s.soften;
    // Off controls show the defaults, so switching one on starts from them.
    $("limits-on").checked = !!s.limits;
    const limits = s.limits || { min: 0, max: 90 };
    $("limit-min").value = limits.min;
    $("limit-max").value = limits.max;
    $("end-on").checked = !!s.endRotation;
    $("end-on").disabled = !limb.endRotationAllowed;
    $("end-note").hidden = limb.endRotationAllowed;
    const end = s.endRotation || { x: 0, y: 0, z: 0 };
    $("end-x").value = end.x;
    $("end-y").value = end.y;
    $("end-z").value = end.z;
    showControlValues();
  }

  function showControlValues() {
    $("twist-out").textContent = `${numberOf("twist")}°`;
    $("weight-out").textContent = numberOf("weight").toFixed(2);
    $("soften-out").textContent = numberOf("soften").toFixed(2);
  }

  function storeControls() {
    const s = limbs.get(selected).settings;
    s.twist = numberOf("twist");
    s.weight = numberOf("weight");
    s.soften = numberOf("soften");
    s.limits = $("limits-on").checked ? { min: numberOf("limit-min"), max: numberOf("limit-max") }
                                      : null;
    s.endRotation = $("end-on").checked && !$("end-on").disabled
        ? { x: numberOf("end-x"), y: numberOf("end-y"), z: numberOf("end-z") } : null;
    showControlValues();
    markDirty();
  }

  function selectLimb(name) {
    selected = name;
    loadControls();
  }

  $("limb").addEventListener("change", () => selectLimb($("limb").value));
  for (const element of document.querySelectorAll("#limb-controls input")) {
    element.addEventListener("input", storeControls);
  }
  $("reset").addEventListener("click", () => {
    const limb = limbs.get(selected);
    limb.settings = defaultSettings(limb);
    loadControls();
    markDirty();
  });

  // --- the hook for tests and scripts ------------------------------------------
  const array = (v) => [v.x, v.y, v.z];

  function set(name, settings) {
    const s = limbs.get(name).settings;
    Object.assign(s, settings);
    if (name === selected) loadControls();
    markDirty();
    return idle();
  }

  function setPoint(name, kind, p) {
    limbs.get(name).settings[kind].set(p.x, p.y, p.z);
    markDirty();
    return idle();
  }

  // A limb as three.js has it now: world positions of its joints, their
  // local and rest quaternions, the end's matrixWorld, the answer applied
  // and the frames and settings of the request it answered.
  function state(name) {
    const limb = limbs.get(name);
    const s = limb.settings;
    return {
      outcome: limb.answer ? limb.answer.outcome : null,
      answer: limb.answer,
      target: array(s.target),
      pole: array(s.pole),
      world: limb.joints.map((joint) => array(worldOf(joint))),
      local: limb.joints.map((joint) => [...joint.quaternion.toArray()]),
      rest: limb.rest.map((q) => [...q.toArray()]),
      endMatrixWorld: [...limb.joints[2].matrixWorld.elements],
      sentFrames: limb.sentFrames,
      sentSettings: limb.sentSettings && {
        ...limb.sentSettings, target: array(limb.sentSettings.target),
        pole: array(limb.sentSettings.pole) },
      endRotationQuat: s.endRotation ? [...endRotationQuat(s.endRotation).toArray()] : null,
      label: labels.get(name).textContent,
      row: rows.get(name).dataset.outcome,
    };
  }

  function handleToClient(name, kind) {
    const p = limbs.get(name).settings[kind].clone().project(camera);
    const rect = canvas.getBoundingClientRect();
    return { x: rect.left + ((p.x + 1) / 2) * rect.width,
             y: rect.top + ((1 - p.y) / 2) * rect.height };
  }

  window.rig = {
    limbNames, stats, idle, set, state, handleToClient,
    drawn: renderer !== null,  // false when WebGL is missing (solved, not drawn)
    setTarget: (name, p) => setPoint(name, "target", p),
    setPole: (name, p) => setPoint(name, "pole", p),
    cameraDirection: () => array(cameraDirection()),
    selectLimb,
  };

  setRestPose();
  loadControls();
  resize();
  requestAnimationFrame(frame);
})();
