// locoman viewer page: 3D playback, plots synced to the time slider and the
// run's summary, from the view data (view.json) and summary.json inlined in
// the page. Every position drawn comes from the data (computed by the C++
// model's kinematics); the page only places shapes at them.
(function () {
  'use strict';
  var issues = window.locomanIssues || {errors: [], blocked: []};
  function $(id) { return document.getElementById(id); }

  // Display constants (drawing only).
  var FORCE_SCALE_M_PER_N = 0.003;   // arrow length per newton
  var MIN_ARROW_N = 0.5;             // forces below this are not drawn
  var LEG_RADIUS_M = 0.018;
  var JOINT_RADIUS_M = 0.028;
  var ARROW_RADIUS_M = 0.006;
  var GRID_CELL_M = 0.5, GRID_HALF_CELLS = 40;
  // Camera offsets from the robot at the start (URL hash view=NAME).
  var CAMERA_PRESETS = {front: [0.95, -1.2, 0.45], behind: [-1.5, -0.9, 0.75], side: [0, -1.6, 0.3], top: [0.01, 0, 2.2]};
  var PLOT_HEIGHT_PX = 112;
  var PLOT_LEFT_PX = 62, PLOT_RIGHT_PX = 12, PLOT_TOP_PX = 16, PLOT_BOTTOM_PX = 16;

  var V = null, S = null;
  try {
    V = JSON.parse($('view-data').textContent);
  } catch (e) {
    issues.errors.push('view data unreadable: ' + e.message);
  }
  try {
    S = JSON.parse($('summary-data').textContent);
  } catch (e) {
    issues.errors.push('summary.json unreadable: ' + e.message);
  }
  if (!V || V.format !== 'locoman-view' || !V.series || !(V.samples > 0)) {
    if (V) issues.errors.push('view data has no samples');
    report(false);
    return;
  }

  // Series from the run log (`locoman view --series`): each path's value at every cycle from first_tick.
  var X = null;
  try {
    X = JSON.parse($('log-series-data').textContent);
  } catch (e) {
    issues.errors.push('log series unreadable: ' + e.message);
  }
  var ser = V.series, N = V.samples, T = ser.t_s;
  function logSeries(k) {
    var c = X.series[k];
    return function (i) {
      var j = ser.tick[i] - X.first_tick;
      return j >= 0 && j < c.values.length ? c.values[j] : null;
    };
  }
  // Why the run failed (summary.json): the failing phase, its reason and time; the abort limit it broke.
  var failure = (function () {
    if (!S || S.ok !== false) return null;
    var f = {reason: S.reason || S.status || 'failed', t: null, phase: null, why: null, limits: {}};
    (S.phases || []).forEach(function (p, k) {
      if (f.phase === null && (p.outcome === 'failed' || p.outcome === 'aborted')) {
        f.phase = k + ' ' + p.name;
        f.why = p.reason;
        if (typeof p.end_tick === 'number') f.t = p.end_tick * V.tick_s;
      }
    });
    var m = /at t=([0-9.]+) s/.exec(f.reason);
    if (f.t === null && m) f.t = Number(m[1]);
    var re = /abort\.(max_abs_pitch_rad|max_abs_roll_rad|min_height_m) ([-0-9.eE]+)/g, l;
    while ((l = re.exec(f.reason)) !== null) f.limits[l[1]] = Number(l[2]);
    return f;
  })();
  var H = V.plan ? V.plan.horizon : 0;
  var NB = V.boxes.length;
  var cur = 0, playing = false, playT = 0, lastFrameMs = null;
  var mode = 'none', view = null, plots = [], plotsDrawn = 0, failureMarkers = 0, limitLines = 0;
  var phaseNames = V.phase_names || [];

  function phaseName(p) { return phaseNames[p] !== undefined ? phaseNames[p] : 'phase ' + p; }
  function v3(name, i, k, stride) {
    var a = ser[name], o = (i * stride + k) * 3;
    return [a[o], a[o + 1], a[o + 2]];
  }
  function q4(name, i, k, stride) {
    var a = ser[name], o = (i * stride + k) * 4;
    return [a[o], a[o + 1], a[o + 2], a[o + 3]];
  }
  function fmt(v, d) {
    if (v === null || v === undefined || (typeof v === 'number' && !isFinite(v))) return '-';
    return typeof v === 'number' ? v.toFixed(d === undefined ? 3 : d) : String(v);
  }
  function esc(s) {
    return String(s).replace(/[&<>"]/g, function (c) { return {'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;'}[c]; });
  }
  // Last sample at or before time t.
  function indexAt(t) {
    var lo = 0, hi = N - 1;
    if (t <= T[0]) return 0;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (T[mid] <= t) lo = mid; else hi = mid;
    }
    return lo;
  }
  function nearestIndex(t) {
    var i = indexAt(t);
    if (i + 1 < N && Math.abs(T[i + 1] - t) < Math.abs(T[i] - t)) return i + 1;
    return i;
  }

  // ---------------------------------------------------------------- 3D (three.js)
  function webglAvailable() {
    try {
      var c = document.createElement('canvas');
      return !!(window.WebGLRenderingContext && (c.getContext('webgl') || c.getContext('experimental-webgl')));
    } catch (e) {
      return false;
    }
  }

  function ThreeView(container) {
    var self = this;
    var w = container.clientWidth, h = container.clientHeight;
    var renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(w, h);
    container.appendChild(renderer.domElement);
    var scene = new THREE.Scene();
    scene.background = new THREE.Color(0xdfe5ec);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x707a88, 0.85));
    var sun = new THREE.DirectionalLight(0xffffff, 0.55);
    sun.position.set(2, -3, 5);
    scene.add(sun);
    var camera = new THREE.PerspectiveCamera(45, w / h, 0.02, 200);
    camera.up.set(0, 0, 1);
    var controls = new THREE.OrbitControls(camera, renderer.domElement);

    var ground = new THREE.Mesh(new THREE.PlaneBufferGeometry(60, 60), new THREE.MeshLambertMaterial({color: 0xb8bfc9}));
    scene.add(ground);
    // Ground grid, 0.5 m spacing, just above the ground mesh; drawn as 0.5 m
    // pieces because some software renderers drop lines that cross the near plane.
    var gridPts = [];
    for (var gi = -GRID_HALF_CELLS; gi <= GRID_HALF_CELLS; ++gi)
      for (var gj = -GRID_HALF_CELLS; gj < GRID_HALF_CELLS; ++gj) {
        var a = gi * GRID_CELL_M, b0 = gj * GRID_CELL_M, b1 = b0 + GRID_CELL_M;
        gridPts.push(a, b0, 0.002, a, b1, 0.002, b0, a, 0.002, b1, a, 0.002);
      }
    var gridGeo = new THREE.BufferGeometry();
    var gridAttr = new THREE.BufferAttribute(new Float32Array(gridPts), 3);
    if (gridGeo.setAttribute) gridGeo.setAttribute('position', gridAttr); else gridGeo.addAttribute('position', gridAttr);
    scene.add(new THREE.LineSegments(gridGeo, new THREE.LineBasicMaterial({color: 0x7d8898})));

    function mat(color) { return new THREE.MeshLambertMaterial({color: color}); }
    var unitBox = new THREE.BoxBufferGeometry(1, 1, 1);
    function box(size, color) {
      var m = new THREE.Mesh(unitBox, mat(color));
      m.scale.set(size[0], size[1], size[2]);
      scene.add(m);
      return m;
    }
    function sphere(r, color) {
      var m = new THREE.Mesh(new THREE.SphereBufferGeometry(r, 16, 12), mat(color));
      scene.add(m);
      return m;
    }
    function rod(r, color) {
      var m = new THREE.Mesh(new THREE.CylinderBufferGeometry(r, r, 1, 14), mat(color));
      scene.add(m);
      return m;
    }
    var Y = new THREE.Vector3(0, 1, 0), ta = new THREE.Vector3(), tb = new THREE.Vector3(), td = new THREE.Vector3();
    function placeRod(m, a, b) {
      ta.set(a[0], a[1], a[2]);
      tb.set(b[0], b[1], b[2]);
      td.subVectors(tb, ta);
      var len = td.length();
      m.visible = len > 1e-6;  // a boolean: three.js hides only on visible === false
      if (!m.visible) return;
      m.position.addVectors(ta, tb).multiplyScalar(0.5);
      m.quaternion.setFromUnitVectors(Y, td.normalize());
      m.scale.set(1, len, 1);
    }
    function pose(m, p, q) {
      m.position.set(p[0], p[1], p[2]);
      m.quaternion.set(q[0], q[1], q[2], q[3]);
    }
    // An arrow from `at` along the force f: a shaft and a cone head (unit shapes, scaled).
    var shaftGeo = new THREE.CylinderBufferGeometry(ARROW_RADIUS_M, ARROW_RADIUS_M, 1, 10);
    var headGeo = new THREE.ConeBufferGeometry(2.4 * ARROW_RADIUS_M, 1, 14);
    function arrow(color) {
      var g = new THREE.Group(), m = mat(color);
      g.shaft = new THREE.Mesh(shaftGeo, m);
      g.head = new THREE.Mesh(headGeo, m);
      g.add(g.shaft);
      g.add(g.head);
      scene.add(g);
      return g;
    }
    function placeArrow(a, at, f, visible) {
      var n = Math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
      a.visible = !!visible && n >= MIN_ARROW_N;  // three.js hides only on visible === false
      if (!a.visible) return;
      var len = n * FORCE_SCALE_M_PER_N, head = Math.min(0.045, 0.4 * len);
      a.position.set(at[0], at[1], at[2]);
      a.quaternion.setFromUnitVectors(Y, td.set(f[0] / n, f[1] / n, f[2] / n));
      a.shaft.scale.set(1, len - head, 1);
      a.shaft.position.set(0, 0.5 * (len - head), 0);
      a.head.scale.set(1, head, 1);
      a.head.position.set(0, len - 0.5 * head, 0);
    }

    var R = V.robot;
    var trunk = box(R.trunk_size_m, 0x3d5a80);
    var legRods = [], joints = [], feet = [];
    for (var leg = 0; leg < 4; ++leg) {
      for (var s = 0; s < 3; ++s) legRods.push(rod(s === 0 ? LEG_RADIUS_M * 0.8 : LEG_RADIUS_M, s === 2 ? 0x4a4e69 : 0x22223b));
      for (var j = 0; j < 3; ++j) joints.push(sphere(JOINT_RADIUS_M, 0xef8354));
      feet.push(sphere(R.foot_radius_m, 0x1d2330));
    }
    var armRod = rod(R.arm_link_radius_m, 0x8d99ae);
    var armHinge = sphere(R.arm_link_radius_m * 1.5, 0xef8354);
    var gripper = sphere(R.arm_link_radius_m * 1.4, 0xd90429);
    var boxes = V.boxes.map(function (b) { return box(b.size_m, 0xc08a3e); });
    var door = null, handle = null;
    if (V.door) {
      door = box(V.door.panel_size_m, 0x9c6644);
      handle = box(V.door.handle_size_m, 0x2b2d42);
      V.door.frame.forEach(function (f) { pose(box(f.size_m, 0x6b4f3a), f.centre_m, f.quat_xyzw); });
    }
    var measured = [], planned = [];
    for (var k = 0; k < 4; ++k) {
      measured.push(arrow(0x2e9e4f));
      planned.push(arrow(0xf28c28));
    }
    var fmArrow = arrow(0xc2185b);
    var planLine = null, planPts = null;
    if (H > 0) {
      var g = new THREE.BufferGeometry();
      var attr = new THREE.BufferAttribute(new Float32Array(H * 3), 3);
      if (g.setAttribute) g.setAttribute('position', attr); else g.addAttribute('position', attr);
      // Drawn through the trunk (the planned CoM path mostly lies inside it).
      planLine = new THREE.Line(g, new THREE.LineBasicMaterial({color: 0x1565c0, depthTest: false}));
      planPts = new THREE.Points(g, new THREE.PointsMaterial({color: 0x1565c0, size: 0.03, depthTest: false}));
      planLine.renderOrder = planPts.renderOrder = 10;
      scene.add(planLine);
      scene.add(planPts);
    }

    var p0 = v3('base_p_m', 0, 0, 1);
    var eye = CAMERA_PRESETS[cameraPreset()] || CAMERA_PRESETS.front;
    controls.target.set(p0[0], p0[1], p0[2]);
    camera.position.set(p0[0] + eye[0], p0[1] + eye[1], p0[2] + eye[2]);
    controls.update();
    var lastBase = p0;

    this.canvas = renderer.domElement;
    this.render = function () { renderer.render(scene, camera); };
    controls.addEventListener('change', function () { self.render(); });
    this.resize = function () {
      var w2 = container.clientWidth, h2 = container.clientHeight;
      renderer.setSize(w2, h2);
      camera.aspect = w2 / h2;
      camera.updateProjectionMatrix();
      self.render();
    };
    this.show = function (i, opt) {
      var p = v3('base_p_m', i, 0, 1);
      pose(trunk, p, q4('base_q_xyzw', i, 0, 1));
      for (var leg = 0; leg < 4; ++leg) {
        var c = [0, 1, 2, 3].map(function (j) { return v3('legs_m', i, leg * 4 + j, 16); });
        for (var s = 0; s < 3; ++s) {
          placeRod(legRods[leg * 3 + s], c[s], c[s + 1]);
          joints[leg * 3 + s].position.set(c[s][0], c[s][1], c[s][2]);
        }
        feet[leg].position.set(c[3][0], c[3][1], c[3][2]);
        placeArrow(measured[leg], c[3], v3('foot_force_n', i, leg, 4), opt.measured);
        placeArrow(planned[leg], c[3], ser.plan_force_n ? v3('plan_force_n', i, leg, 4) : [0, 0, 0],
                   !!(opt.planned && ser.has_plan && ser.has_plan[i] === 1));
      }
      var hinge = v3('arm_m', i, 0, 2), grip = v3('arm_m', i, 1, 2);
      placeRod(armRod, hinge, grip);
      armHinge.position.set(hinge[0], hinge[1], hinge[2]);
      gripper.position.set(grip[0], grip[1], grip[2]);
      placeArrow(fmArrow, grip, v3('fm_n', i, 0, 1), true);
      for (var b = 0; b < NB; ++b) {
        pose(boxes[b], v3('box_p_m', i, b, NB), q4('box_q_xyzw', i, b, NB));
        boxes[b].material.color.setHex((ser.attached_mask[i] >>> b) & 1 ? 0xe9b44c : 0xc08a3e);
      }
      if (door) {
        pose(door, v3('door_p_m', i, 0, 1), q4('door_q_xyzw', i, 0, 1));
        pose(handle, v3('handle_p_m', i, 0, 1), q4('handle_q_xyzw', i, 0, 1));
      }
      if (planLine) {
        var pos = planLine.geometry.attributes.position, n = 0;
        for (var k = 0; k < H; ++k) {
          var o = (i * H + k) * 3, x = ser.plan_com_m[o];
          if (x === null) break;
          pos.setXYZ(k, x, ser.plan_com_m[o + 1], ser.plan_com_m[o + 2]);
          ++n;
        }
        pos.needsUpdate = true;
        planLine.geometry.setDrawRange(0, n);
        planLine.visible = planPts.visible = !!(opt.plan && n > 1 && ser.has_plan[i] === 1);
      }
      if (opt.follow) {
        var d = [p[0] - lastBase[0], p[1] - lastBase[1], p[2] - lastBase[2]];
        camera.position.x += d[0]; camera.position.y += d[1]; camera.position.z += d[2];
        controls.target.x += d[0]; controls.target.y += d[1]; controls.target.z += d[2];
        controls.update();
      }
      lastBase = p;
      self.render();
    };
    // Distinct colours on a coarse grid of the drawn image (a blank view has one).
    this.colours = function () {
      var gl = renderer.getContext(), wd = gl.drawingBufferWidth, ht = gl.drawingBufferHeight;
      var px = new Uint8Array(4), seen = {};
      for (var y = 0; y < 24; ++y)
        for (var x = 0; x < 32; ++x) {
          gl.readPixels(Math.floor((x + 0.5) * wd / 32), Math.floor((y + 0.5) * ht / 24), 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
          seen[px[0] + ',' + px[1] + ',' + px[2]] = 1;
        }
      return Object.keys(seen).length;
    };
  }

  // ---------------------------------------------------------------- 3D fallback (canvas 2D)
  // Used when the browser has no WebGL: the same shapes as outlines under a
  // fixed-elevation orbit camera (drag to turn, wheel to zoom).
  function CanvasView(container) {
    var self = this;
    var canvas = document.createElement('canvas');
    container.appendChild(canvas);
    var ctx = canvas.getContext('2d');
    var az = 2.24, el = 0.45, scale = 260, target = v3('base_p_m', 0, 0, 1), following = true;
    var drag = null, lastI = 0, lastOpt = {};
    this.canvas = canvas;
    function qrot(q, v) {
      var x = q[0], y = q[1], z = q[2], w = q[3];
      var ix = w * v[0] + y * v[2] - z * v[1], iy = w * v[1] + z * v[0] - x * v[2];
      var iz = w * v[2] + x * v[1] - y * v[0], iw = -x * v[0] - y * v[1] - z * v[2];
      return [ix * w + iw * -x + iy * -z - iz * -y, iy * w + iw * -y + iz * -x - ix * -z, iz * w + iw * -z + ix * -y - iy * -x];
    }
    // Orthographic view along the azimuth az (world z up) tilted down by el.
    function proj(p) {
      var x = p[0] - target[0], y = p[1] - target[1], z = p[2] - target[2];
      var ca = Math.cos(az), sa = Math.sin(az);
      var xr = ca * x + sa * y, yr = -sa * x + ca * y;
      var ce = Math.cos(el), se = Math.sin(el);
      return [canvas.width / 2 - scale * yr, canvas.height * 0.6 - scale * (z * ce + xr * se)];
    }
    function line(a, b, color, width) {
      var pa = proj(a), pb = proj(b);
      ctx.strokeStyle = color;
      ctx.lineWidth = width || 1;
      ctx.beginPath();
      ctx.moveTo(pa[0], pa[1]);
      ctx.lineTo(pb[0], pb[1]);
      ctx.stroke();
    }
    function boxEdges(c, q, s, color) {
      var corners = [];
      for (var k = 0; k < 8; ++k) {
        var r = qrot(q, [(k & 1 ? 0.5 : -0.5) * s[0], (k & 2 ? 0.5 : -0.5) * s[1], (k & 4 ? 0.5 : -0.5) * s[2]]);
        corners.push([c[0] + r[0], c[1] + r[1], c[2] + r[2]]);
      }
      [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]].forEach(function (e) {
        line(corners[e[0]], corners[e[1]], color, 1.5);
      });
    }
    function forceArrow(at, f, color) {
      var n = Math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
      if (n < MIN_ARROW_N) return;
      var s = FORCE_SCALE_M_PER_N;
      line(at, [at[0] + s * f[0], at[1] + s * f[1], at[2] + s * f[2]], color, 2);
    }
    this.resize = function () {
      canvas.width = container.clientWidth;
      canvas.height = container.clientHeight;
      self.show(lastI, lastOpt);
    };
    this.render = function () { self.show(lastI, lastOpt); };
    this.show = function (i, opt) {
      lastI = i;
      lastOpt = opt;
      var p = v3('base_p_m', i, 0, 1);
      if (opt.follow) target = p;
      ctx.fillStyle = '#dfe5ec';
      ctx.fillRect(0, 0, canvas.width, canvas.height);
      var gx = Math.round(target[0]), gy = Math.round(target[1]);
      for (var k = -4; k <= 4; ++k) {
        line([gx + k * 0.5, gy - 2, 0], [gx + k * 0.5, gy + 2, 0], '#aab3bf');
        line([gx - 2, gy + k * 0.5, 0], [gx + 2, gy + k * 0.5, 0], '#aab3bf');
      }
      if (V.door) V.door.frame.forEach(function (f) { boxEdges(f.centre_m, f.quat_xyzw, f.size_m, '#6b4f3a'); });
      if (V.door) {
        boxEdges(v3('door_p_m', i, 0, 1), q4('door_q_xyzw', i, 0, 1), V.door.panel_size_m, '#9c6644');
        boxEdges(v3('handle_p_m', i, 0, 1), q4('handle_q_xyzw', i, 0, 1), V.door.handle_size_m, '#2b2d42');
      }
      for (var b = 0; b < NB; ++b) boxEdges(v3('box_p_m', i, b, NB), q4('box_q_xyzw', i, b, NB), V.boxes[b].size_m, '#c08a3e');
      boxEdges(p, q4('base_q_xyzw', i, 0, 1), V.robot.trunk_size_m, '#3d5a80');
      for (var leg = 0; leg < 4; ++leg) {
        var c = [0, 1, 2, 3].map(function (j) { return v3('legs_m', i, leg * 4 + j, 16); });
        for (var s = 0; s < 3; ++s) line(c[s], c[s + 1], '#22223b', 3);
        if (opt.measured) forceArrow(c[3], v3('foot_force_n', i, leg, 4), '#2e9e4f');
        if (opt.planned && ser.plan_force_n && ser.has_plan[i] === 1) forceArrow(c[3], v3('plan_force_n', i, leg, 4), '#f28c28');
      }
      line(v3('arm_m', i, 0, 2), v3('arm_m', i, 1, 2), '#8d99ae', 4);
      forceArrow(v3('arm_m', i, 1, 2), v3('fm_n', i, 0, 1), '#c2185b');
      if (H > 0 && opt.plan && ser.has_plan[i] === 1) {
        for (var k2 = 0; k2 + 1 < H; ++k2) {
          var o = (i * H + k2) * 3, pc = ser.plan_com_m;
          if (pc[o + 3] === null || pc[o] === null) break;
          line([pc[o], pc[o + 1], pc[o + 2]], [pc[o + 3], pc[o + 4], pc[o + 5]], '#1565c0', 2);
        }
      }
    };
    this.colours = function () {
      var d = ctx.getImageData(0, 0, canvas.width, canvas.height).data, seen = {};
      for (var y = 0; y < 24; ++y)
        for (var x = 0; x < 32; ++x) {
          var o = (Math.floor((y + 0.5) * canvas.height / 24) * canvas.width + Math.floor((x + 0.5) * canvas.width / 32)) * 4;
          seen[d[o] + ',' + d[o + 1] + ',' + d[o + 2]] = 1;
        }
      return Object.keys(seen).length;
    };
    canvas.addEventListener('mousedown', function (e) { drag = [e.clientX, e.clientY, az, el]; });
    window.addEventListener('mouseup', function () { drag = null; });
    window.addEventListener('mousemove', function (e) {
      if (!drag) return;
      az = drag[2] - (e.clientX - drag[0]) * 0.01;
      el = Math.max(0.0, Math.min(1.5, drag[3] + (e.clientY - drag[1]) * 0.01));
      self.render();
    });
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      scale *= e.deltaY > 0 ? 0.9 : 1.1;
      self.render();
    });
    self.resize();
  }

  // ---------------------------------------------------------------- plots
  var phaseBands = [];
  (function () {
    var start = 0;
    for (var i = 1; i <= N; ++i)
      if (i === N || ser.phase[i] !== ser.phase[start]) {
        phaseBands.push({t0: T[start], t1: i < N ? T[i] : T[N - 1], phase: ser.phase[start]});
        start = i;
      }
  })();
  var tMin = T[0], tMax = Math.max(T[N - 1], T[0] + 1e-3);

  function series(label, color, get, dash) { return {label: label, color: color, get: get, dash: dash}; }
  function col(name) { return function (i) { return ser[name][i]; }; }
  function comp(name, k, stride, width) { return function (i) { return ser[name][i * stride * width + k]; }; }

  function plotDefs() {
    var d = [];
    var h = [series('trunk z', '#3d5a80', col('trunk_z_m')), series('CoM z', '#2e9e4f', col('com_z_m'))];
    if (ser.trunk_z_ref_m) h.push(series('trunk z ref', '#3d5a80', col('trunk_z_ref_m'), [5, 4]));
    if (ser.com_z_ref_m) h.push(series('CoM z ref (MPC)', '#2e9e4f', col('com_z_ref_m'), [5, 4]));
    d.push({title: 'height', unit: 'm', series: h});
    var p = [series('pitch', '#c2185b', comp('rpy_rad', 1, 1, 3)), series('roll', '#7b1fa2', comp('rpy_rad', 0, 1, 3))];
    if (ser.pitch_ref_rad) p.push(series('pitch ref (MPC)', '#c2185b', col('pitch_ref_rad'), [5, 4]));
    var limits = [];
    ['max_abs_pitch_rad', 'max_abs_roll_rad'].forEach(function (k) {
      if (failure && failure.limits[k] !== undefined)
        limits.push({value: failure.limits[k], label: k}, {value: -failure.limits[k], label: ''});
    });
    d.push({title: 'pitch and roll', unit: 'rad', series: p, limits: limits});
    var o = [];
    if (ser.object_z_m) o.push(series('object z', '#c08a3e', col('object_z_m')));
    if (ser.door_angle_rad) {
      o.push(series('door angle [rad]', '#9c6644', col('door_angle_rad')));
      o.push(series('handle angle [rad]', '#2b2d42', col('handle_angle_rad')));
    }
    if (o.length) d.push({title: ser.door_angle_rad ? 'object height / door' : 'object height', unit: ser.door_angle_rad ? '' : 'm', series: o});
    // What the MPC was given (view.json), and beside it what the planner published (the run log:
    // `view` adds it), so "the MPC got none" shows.
    var fm = [series('f_m x (MPC)', '#d32f2f', comp('fm_n', 0, 1, 3)), series('f_m y (MPC)', '#388e3c', comp('fm_n', 1, 1, 3)),
      series('f_m z (MPC)', '#1976d2', comp('fm_n', 2, 1, 3))];
    var chosen = [];
    if (X) X.series.forEach(function (c, k) {
      var planned = /^state\.pipeline\.published\.force_on_robot_n\[0\]\.xyz\[([0-2])\]$/.exec(c.path);
      if (planned) fm.push(series('f_m ' + 'xyz'[Number(planned[1])] + ' planned (published)', ['#d32f2f', '#388e3c', '#1976d2'][Number(planned[1])], logSeries(k), [6, 3]));
      else chosen.push(series(c.path, ['#3d5a80', '#c2185b', '#2e9e4f', '#ef6c00', '#6a1b9a', '#00838f'][chosen.length % 6], logSeries(k)));
    });
    d.push({title: 'manipulation force f_m: given to the MPC (solid), published by the planner (dashed)', unit: 'N', series: fm});
    if (chosen.length) d.push({title: 'from the run log (view --series)', unit: '', series: chosen});
    d.push({title: 'arm joint', unit: 'rad', series: [series('q (driver, CAN)', '#1d2330', col('arm_q_rad')),
      series('q (simulator)', '#8d99ae', col('arm_q_sim_rad'), [4, 3])]});
    d.push({title: 'arm torque', unit: 'N m', series: [series('tau (driver, CAN)', '#d90429', col('arm_tau_nm')),
      series('tau (simulator)', '#f28c28', col('arm_tau_sim_nm'), [4, 3])]});
    d.push({title: 'MPC status (0 = optimal) and failures', unit: '', step: true, series: [
      series('status', '#6a1b9a', col('mpc_status')), series('failures', '#c62828', col('mpc_failures')),
      series('arm faults', '#ef6c00', col('arm_fault_flags'))]});
    return d;
  }

  function Plot(def, parent, withLabels) {
    var self = this;
    var wrap = document.createElement('div');
    wrap.className = 'plot';
    var canvas = document.createElement('canvas');
    wrap.appendChild(canvas);
    var legend = document.createElement('div');
    legend.className = 'legend';
    legend.innerHTML = def.series.map(function (s) {
      return '<span style="color:' + s.color + '">&#9473; ' + esc(s.label) + '</span>';
    }).join('');
    wrap.appendChild(legend);
    parent.appendChild(wrap);
    var base = document.createElement('canvas');
    var ctx = canvas.getContext('2d');
    var lo = Infinity, hi = -Infinity;
    def.series.forEach(function (s) {
      for (var i = 0; i < N; ++i) {
        var v = s.get(i);
        if (v !== null && isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
      }
    });
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-9) { var m = Math.max(Math.abs(hi) * 0.1, def.step ? 1 : 1e-3); lo -= m; hi += m; }
    var pad = (hi - lo) * 0.08;
    lo -= pad; hi += pad;
    this.def = def;
    this.canvas = canvas;
    this.drawn = false;
    function x(t, w) { return PLOT_LEFT_PX + (t - tMin) / (tMax - tMin) * (w - PLOT_LEFT_PX - PLOT_RIGHT_PX); }
    function y(v, h) { return PLOT_TOP_PX + (hi - v) / (hi - lo) * (h - PLOT_TOP_PX - PLOT_BOTTOM_PX); }
    this.timeAt = function (px) {
      var w = canvas.width;
      return tMin + (px - PLOT_LEFT_PX) / (w - PLOT_LEFT_PX - PLOT_RIGHT_PX) * (tMax - tMin);
    };
    this.layout = function () {
      var w = Math.max(200, wrap.clientWidth), h = PLOT_HEIGHT_PX;
      canvas.width = base.width = w;
      canvas.height = base.height = h;
      var g = base.getContext('2d');
      g.fillStyle = '#fff';
      g.fillRect(0, 0, w, h);
      phaseBands.forEach(function (b) {
        var x0 = x(b.t0, w), x1 = x(b.t1, w);
        g.fillStyle = 'hsl(' + ((b.phase * 67 + 200) % 360) + ',55%,93%)';
        g.fillRect(x0, PLOT_TOP_PX, Math.max(1, x1 - x0), h - PLOT_TOP_PX - PLOT_BOTTOM_PX);
        if (withLabels && x1 - x0 > 36) {
          g.fillStyle = '#556';
          g.font = '10px sans-serif';
          g.fillText(phaseName(b.phase), x0 + 3, PLOT_TOP_PX + 10);
        }
      });
      g.strokeStyle = '#99a';
      g.lineWidth = 1;
      g.strokeRect(PLOT_LEFT_PX, PLOT_TOP_PX, w - PLOT_LEFT_PX - PLOT_RIGHT_PX, h - PLOT_TOP_PX - PLOT_BOTTOM_PX);
      g.fillStyle = '#223';
      g.font = 'bold 11px sans-serif';
      g.fillText(def.title + (def.unit ? ' [' + def.unit + ']' : ''), PLOT_LEFT_PX, 11);
      g.font = '10px monospace';
      g.fillStyle = '#556';
      [hi - pad, (hi + lo) / 2, lo + pad].forEach(function (v) {
        var yy = y(v, h);
        g.fillText(v.toPrecision(3), 2, yy + 3);
        g.strokeStyle = '#e3e6ee';
        g.beginPath(); g.moveTo(PLOT_LEFT_PX, yy); g.lineTo(w - PLOT_RIGHT_PX, yy); g.stroke();
      });
      var step = Math.pow(10, Math.floor(Math.log10((tMax - tMin) / 6 || 1)));
      if ((tMax - tMin) / step > 12) step *= 2;
      if ((tMax - tMin) / step > 12) step *= 2.5;
      for (var t = Math.ceil(tMin / step) * step; t <= tMax + 1e-9; t += step) {
        var xx = x(t, w);
        g.fillText(t.toFixed(step < 1 ? 1 : 0), xx - 8, h - 4);
      }
      var points = 0;
      def.series.forEach(function (s) {
        g.strokeStyle = s.color;
        g.lineWidth = 1.4;
        g.setLineDash(s.dash || []);
        g.beginPath();
        var pen = false, prevY = 0;
        for (var i = 0; i < N; ++i) {
          var v = s.get(i);
          if (v === null || !isFinite(v)) { pen = false; continue; }
          var xx = x(T[i], w), yy = y(v, h);
          if (!pen) g.moveTo(xx, yy);
          else if (def.step) { g.lineTo(xx, prevY); g.lineTo(xx, yy); }
          else g.lineTo(xx, yy);
          pen = true;
          prevY = yy;
          ++points;
        }
        g.stroke();
        g.setLineDash([]);
      });
      (def.limits || []).forEach(function (l) {
        var yy = y(l.value, h);
        g.strokeStyle = '#c62828';
        g.lineWidth = 1;
        g.setLineDash([2, 3]);
        g.beginPath(); g.moveTo(PLOT_LEFT_PX, yy); g.lineTo(w - PLOT_RIGHT_PX, yy); g.stroke();
        g.setLineDash([]);
        if (l.label) { g.fillStyle = '#c62828'; g.font = '10px sans-serif'; g.fillText('abort limit ' + l.label, PLOT_LEFT_PX + 4, yy - 2); }
      });
      self.limitLines = (def.limits || []).length;
      if (failure && failure.t !== null) {
        var fx = x(failure.t, w);
        g.strokeStyle = '#b71c1c';
        g.lineWidth = 2;
        g.setLineDash([6, 3]);
        g.beginPath(); g.moveTo(fx, PLOT_TOP_PX); g.lineTo(fx, h - PLOT_BOTTOM_PX); g.stroke();
        g.setLineDash([]);
        g.fillStyle = '#b71c1c';
        g.font = 'bold 10px sans-serif';
        g.fillText(failure.why || 'failed', Math.min(fx + 3, w - PLOT_RIGHT_PX - 60), PLOT_TOP_PX + 22);
      }
      self.failureMarked = !!(failure && failure.t !== null);
      self.drawn = points >= 2;
      self.cursor(cur);
    };
    this.cursor = function (i) {
      var w = canvas.width, h = canvas.height;
      ctx.drawImage(base, 0, 0);
      var xx = x(T[i], w);
      ctx.strokeStyle = '#d90429';
      ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.moveTo(xx, PLOT_TOP_PX); ctx.lineTo(xx, h - PLOT_BOTTOM_PX); ctx.stroke();
    };
    canvas.addEventListener('mousemove', function (e) {
      var r = canvas.getBoundingClientRect();
      var i = nearestIndex(self.timeAt((e.clientX - r.left) * canvas.width / r.width));
      var lines = ['t = ' + T[i].toFixed(3) + ' s  (tick ' + ser.tick[i] + ', ' + phaseName(ser.phase[i]) + ')'];
      def.series.forEach(function (s) { lines.push(s.label + ': ' + fmt(s.get(i), 4)); });
      var tip = $('tooltip');
      tip.textContent = lines.join('\n');
      tip.style.display = 'block';
      tip.style.left = Math.min(window.innerWidth - 260, e.clientX + 14) + 'px';
      tip.style.top = (e.clientY + 14) + 'px';
    });
    canvas.addEventListener('mouseleave', function () { $('tooltip').style.display = 'none'; });
    canvas.addEventListener('click', function (e) {
      var r = canvas.getBoundingClientRect();
      pause();
      setIndex(nearestIndex(self.timeAt((e.clientX - r.left) * canvas.width / r.width)));
    });
  }

  // ---------------------------------------------------------------- summary panel
  function table(rows) {
    return '<table>' + rows.map(function (r) {
      return '<tr><td>' + esc(r[0]) + '</td><td class="num">' + r[1] + '</td></tr>';
    }).join('') + '</table>';
  }
  function value(v) {
    if (typeof v === 'boolean') return v ? '<span class="ok">yes</span>' : '<span class="fail">no</span>';
    if (typeof v === 'number') return esc(Number.isInteger(v) ? String(v) : String(Number(v.toPrecision(6))));
    if (v === null || v === undefined) return '-';
    if (typeof v === 'object') return esc(JSON.stringify(v));
    return esc(v);
  }
  function jump(i, label) { return '<a data-index="' + i + '">' + esc(label) + '</a>'; }
  function buildSummary() {
    var h = [], s = S || {};
    var name = s.mission || s.scenario || V.scenario;
    var notes = s.notes || {};
    var ok = s.ok;
    $('headline').innerHTML = esc(name) + ' &middot; ' + (ok === undefined ? 'no summary' :
      (ok ? '<span class="ok">success</span>' : '<span class="fail">FAILED' +
        (failure && failure.why ? ': ' + esc(failure.why) : '') + (failure && failure.phase ? ' in phase ' + esc(failure.phase) : '') +
        (failure && failure.t !== null ? ' at t = ' + failure.t.toFixed(3) + ' s' : '') + '</span>'));
    if (failure) {
      // The whole reason, wrapped, under the top bar: never in a clipped column.
      var banner = document.createElement('div');
      banner.id = 'failure';
      banner.textContent = 'FAILED: ' + failure.reason;
      $('top').parentNode.insertBefore(banner, $('top').nextSibling);
    }
    h.push('<h3>Run</h3>' + table([
      [s.mission ? 'mission' : 'command', value(name)],
      ['controller', value(s.controller || notes.controller || '-')],
      ['success', ok === undefined ? '-' : value(!!ok)],
      ['status', value(s.status)], ['reason', value(s.reason)],
      ['ticks', value(s.ticks)], ['simulated time [s]', value(s.sim_time_s)],
      ['world', value(V.world)], ['state hash', value(s.state_hash)],
      ['view samples', value(N + ' (every ' + V.sample_every_ticks + ' ticks + events)')]]));
    var phases = s.phases;
    if (Array.isArray(phases) && phases.length) {
      // One block per phase: its outcome and times on one row, then its metrics as rows (no JSON text).
      var rows = [];
      phases.forEach(function (p, k) {
        var t0 = typeof p.start_tick === 'number' ? (p.start_tick * V.tick_s).toFixed(3) : '-';
        var t1 = typeof p.end_tick === 'number' ? (p.end_tick * V.tick_s).toFixed(3) : '-';
        var failed = p.outcome === 'failed' || p.outcome === 'aborted';
        rows.push('<tr><td><b>' + k + ' ' + esc(p.name || '') + '</b>' + (p.type && p.type !== p.name ? ' (' + esc(p.type) + ')' : '') +
          '</td><td class="num">' + (failed ? '<span class="fail">' : '') + esc(p.outcome || '-') + (p.reason ? ': ' + esc(p.reason) : '') +
          (failed ? '</span>' : '') + '<br>' + t0 + '..' + t1 + ' s</td></tr>');
        Object.keys(p).forEach(function (key) {
          if (['name', 'type', 'outcome', 'reason', 'start_tick', 'end_tick'].indexOf(key) >= 0) return;
          var v = p[key];
          if (v && typeof v === 'object' && !Array.isArray(v))
            Object.keys(v).forEach(function (m) { rows.push('<tr><td>&nbsp;&nbsp;' + esc(m) + '</td><td class="num">' + value(v[m]) + '</td></tr>'); });
          else rows.push('<tr><td>&nbsp;&nbsp;' + esc(key) + '</td><td class="num">' + value(v) + '</td></tr>');
        });
      });
      h.push('<h3>Mission phases</h3><table>' + rows.join('') + '</table>');
    } else if (phases && typeof phases === 'object') {
      h.push('<h3>Mission phases</h3>' + table(Object.keys(phases).map(function (k) { return [k, value(phases[k])]; })));
    }
    h.push('<h3>Phase changes</h3>' + table(phaseBands.map(function (b) {
      return [phaseName(b.phase), jump(indexAt(b.t0), 't = ' + b.t0.toFixed(3) + ' s')];
    })));
    var last = N - 1, faults = [];
    for (var i = 1; i < N; ++i)
      if (ser.arm_fault_flags[i] !== ser.arm_fault_flags[i - 1] || ser.arm_state[i] !== ser.arm_state[i - 1])
        faults.push([(V.arm_state_names[ser.arm_state[i]] || ser.arm_state[i]) + ' / faults ' + faultNames(ser.arm_fault_flags[i]),
                     jump(i, 't = ' + T[i].toFixed(3) + ' s')]);
    var arm = [['arm state (end)', value(V.arm_state_names[ser.arm_state[last]] || ser.arm_state[last])],
               ['fault flags (end)', value(faultNames(ser.arm_fault_flags[last]))],
               ['CAN replies missed', value(ser.arm_replies_missed[last])],
               ['MPC solves / failures', value(ser.mpc_solves[last] + ' / ' + ser.mpc_failures[last])]];
    Object.keys(s.metrics || {}).forEach(function (k) {
      if (/^(arm_|can_)/.test(k)) arm.push([k, value(s.metrics[k])]);
    });
    h.push('<h3>Arm / CAN</h3>' + table(arm));
    if (faults.length) h.push('<h3>Arm state changes</h3>' + table(faults));
    if (Object.keys(notes).length) h.push('<h3>Notes</h3>' + table(Object.keys(notes).map(function (k) { return [k, value(notes[k])]; })));
    var metrics = s.metrics || {};
    if (Object.keys(metrics).length) h.push('<h3>Metrics</h3>' + table(Object.keys(metrics).map(function (k) { return [k, value(metrics[k])]; })));
    $('summary').innerHTML = h.join('');
    Array.prototype.forEach.call($('summary').querySelectorAll('a[data-index]'), function (a) {
      a.addEventListener('click', function () { pause(); setIndex(Number(a.getAttribute('data-index'))); });
    });
  }
  function faultNames(flags) {
    if (!flags) return 'none';
    var names = [];
    (V.arm_fault_bits || []).forEach(function (n, b) { if ((flags >>> b) & 1) names.push(n); });
    return names.length ? names.join(', ') : String(flags);
  }

  // ---------------------------------------------------------------- playback
  function options() {
    return {follow: $('follow').checked, measured: $('show-measured').checked, planned: $('show-planned').checked,
            plan: $('show-plan').checked};
  }
  function setIndex(i) {
    cur = Math.max(0, Math.min(N - 1, i));
    playT = T[cur];
    $('slider').value = cur;
    var st = V.qp_status_names[ser.mpc_status[cur]] || ser.mpc_status[cur];
    $('time').textContent = 't = ' + T[cur].toFixed(3) + ' s  ' + phaseName(ser.phase[cur]);
    if (view) view.show(cur, options());
    if (overlay) overlay.textContent = 'tick ' + ser.tick[cur] + '  ' + phaseName(ser.phase[cur]) + '  MPC ' + st +
      (ser.arm_fault_flags[cur] ? '  ARM FAULT ' + faultNames(ser.arm_fault_flags[cur]) : '');
    plots.forEach(function (p) { p.cursor(cur); });
    report(true);
  }
  function frame(ms) {
    if (!playing) return;
    if (lastFrameMs !== null) playT += (ms - lastFrameMs) / 1000 * Number($('speed').value);
    lastFrameMs = ms;
    if (playT >= T[N - 1]) {
      setIndex(N - 1);
      pause();
      return;
    }
    var i = indexAt(playT);
    if (i !== cur) {
      var keep = playT;
      setIndex(i);
      playT = keep;
    }
    window.requestAnimationFrame(frame);
  }
  function play() {
    if (cur >= N - 1) setIndex(0);
    playing = true;
    lastFrameMs = null;
    playT = T[cur];
    $('btn-play').textContent = 'pause';
    window.requestAnimationFrame(frame);
  }
  function pause() {
    playing = false;
    $('btn-play').textContent = 'play';
  }
  function cameraPreset() {
    var m = /[#&]view=([a-z]+)/.exec(window.location.hash);
    return m ? m[1] : 'front';
  }
  function fromHash() {
    var m = /[#&]t=([-0-9.eE]+)/.exec(window.location.hash);
    if (m) setIndex(nearestIndex(Number(m[1])));
  }

  // ---------------------------------------------------------------- status (read by the test)
  // The 3D view's colour count reads pixels back (slow): only at start-up and on a hash change.
  var lastColours = null;
  function report(ready, countColours) {
    var rect = null;
    var el = $('view3d');
    if (el) {
      var r = el.getBoundingClientRect();
      rect = {x: Math.round(r.left), y: Math.round(r.top), w: Math.round(r.width), h: Math.round(r.height)};
    }
    if (ready && view && countColours) {
      try { lastColours = view.colours(); } catch (e) { lastColours = -1; }
    }
    var colours = lastColours;
    var resources = window.performance && performance.getEntriesByType ? performance.getEntriesByType('resource').length : -1;
    if (ready && readyMs === null && window.performance) readyMs = Math.round(performance.now());
    var st = {ready: !!ready, ready_ms: readyMs, renderer: mode, samples: V ? N : 0, index: cur, t: V ? T[cur] : null,
              phase: V ? phaseName(ser.phase[cur]) : null, phase_bands: phaseBands.length,
              plots: plots.length, plots_drawn: plotsDrawn, view_colours: colours, view_rect: rect,
              failure_markers: failureMarkers, limit_lines: limitLines, headline: $('headline').textContent,
              failure_banner: $('failure') ? $('failure').textContent : null,
              log_series: X ? X.series.map(function (c) { return c.path; }) : [],
              resources: resources, errors: issues.errors.slice(0, 20), blocked: issues.blocked.slice(0, 20)};
    var good = ready && issues.errors.length === 0 && issues.blocked.length === 0;
    $('status').textContent = 'LOCOMAN_STATUS ' + JSON.stringify(st);
    $('status-line').textContent = (good ? 'ok' : 'problem: ' + issues.errors.concat(issues.blocked).join('; ')) +
      ' | ' + mode + ' | ' + (V ? N : 0) + ' samples';
    document.title = 'locoman view ' + (good ? 'ok' : 'ERROR') + (V ? ' ' + V.scenario : '');
  }

  // ---------------------------------------------------------------- start
  var overlay = null, readyMs = null;
  function start() {
    var container = $('view3d');
    if (webglAvailable()) {
      try {
        view = new ThreeView(container);
        mode = 'webgl';
      } catch (e) {
        issues.errors.push('WebGL view failed: ' + e.message);
        view = null;
      }
    }
    if (!view) {
      while (container.firstChild) container.removeChild(container.firstChild);
      view = new CanvasView(container);
      mode = 'canvas2d';
    }
    overlay = document.createElement('div');
    overlay.className = 'overlay';
    container.appendChild(overlay);
    buildSummary();
    var defs = plotDefs();
    defs.forEach(function (d, k) { plots.push(new Plot(d, $('plots'), k === 0)); });
    plots.forEach(function (p) { p.layout(); });
    plotsDrawn = plots.filter(function (p) { return p.drawn; }).length;
    failureMarkers = plots.filter(function (p) { return p.failureMarked; }).length;
    limitLines = plots.reduce(function (a, p) { return a + (p.limitLines || 0); }, 0);
    $('slider').max = N - 1;
    $('slider').addEventListener('input', function () { pause(); setIndex(Number($('slider').value)); });
    $('btn-play').addEventListener('click', function () { if (playing) pause(); else play(); });
    $('btn-back').addEventListener('click', function () { pause(); setIndex(cur - 1); });
    $('btn-fwd').addEventListener('click', function () { pause(); setIndex(cur + 1); });
    $('btn-start').addEventListener('click', function () { pause(); setIndex(0); });
    $('btn-end').addEventListener('click', function () { pause(); setIndex(N - 1); });
    ['follow', 'show-measured', 'show-planned', 'show-plan'].forEach(function (id) {
      $(id).addEventListener('change', function () { setIndex(cur); });
    });
    document.addEventListener('keydown', function (e) {
      if (e.target && e.target.tagName === 'SELECT') return;
      if (e.key === ' ') { e.preventDefault(); if (playing) pause(); else play(); }
      else if (e.key === 'ArrowRight') { pause(); setIndex(cur + 1); }
      else if (e.key === 'ArrowLeft') { pause(); setIndex(cur - 1); }
      else if (e.key === 'Home') { pause(); setIndex(0); }
      else if (e.key === 'End') { pause(); setIndex(N - 1); }
    });
    window.addEventListener('hashchange', function () { fromHash(); report(true, true); });
    // Problems after start-up (a late error, a blocked request) update the status too.
    window.addEventListener('error', function () { report(true); });
    document.addEventListener('securitypolicyviolation', function () { report(true); });
    window.addEventListener('resize', function () {
      if (view) view.resize();
      plots.forEach(function (p) { p.layout(); });
    });
    setIndex(0);
    fromHash();
    report(true, true);
    if (/[#&]play=1/.test(window.location.hash)) play();
  }
  try {
    start();
  } catch (e) {
    issues.errors.push('viewer start failed: ' + (e && e.stack ? e.stack : e));
    report(false);
  }
})();
