// robot-sim's arm viewer: a small perspective renderer on a 2-D canvas (orbit, pan, zoom),
// playback of the embedded frames, and a joint plot. Part of robot-sim, MIT OR Apache-2.0.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("run-data").textContent);
  var N = D.joints.length, F = D.t.length;
  function el(id) { return document.getElementById(id); }
  var cv = el("scene"), ctx = cv.getContext("2d");
  var pc = el("plot"), pctx = pc.getContext("2d");
  var hud = el("hud"), state = el("state"), slider = el("slider"), timeEl = el("time");
  var playBtn = el("play"), speedSel = el("speed");
  el("subtitle").textContent = D.subtitle || "";

  // ---- vectors --------------------------------------------------------------------------
  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function mul(a, s) { return [a[0] * s, a[1] * s, a[2] * s]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function len(a) { return Math.sqrt(dot(a, a)); }
  function unit(a) { var l = len(a); return l > 0 ? mul(a, 1 / l) : [0, 0, 0]; }
  function clamp(x, lo, hi) { return x < lo ? lo : x > hi ? hi : x; }
  function pt(f, k) { var p = D.p[f]; return [p[3 * k], p[3 * k + 1], p[3 * k + 2]]; }
  function axisDir(f, j) { var a = D.axes[f]; return [a[3 * j], a[3 * j + 1], a[3 * j + 2]]; }

  // ---- the scene's extent ---------------------------------------------------------------
  var eeP = [], desP = D.desired || null;
  var lo = [0, 0, 0], hi = [0, 0, 0];
  function grow(p) { for (var a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], p[a]); hi[a] = Math.max(hi[a], p[a]); } }
  for (var f0 = 0; f0 < F; f0++) {
    for (var k0 = 0; k0 <= N; k0++) grow(pt(f0, k0));
    eeP.push(pt(f0, N));
    if (desP) grow(desP[f0]);
  }
  var center = mul(add(lo, hi), 0.5);
  var R = 0;
  function reachOf(p) { R = Math.max(R, len(sub(p, center))); }
  reachOf([0, 0, 0]);
  for (var f1 = 0; f1 < F; f1++) {
    for (var k1 = 0; k1 <= N; k1++) reachOf(pt(f1, k1));
    if (desP) reachOf(desP[f1]);
  }
  if (!(R > 1e-6)) R = 0.5;

  // ---- orbit basis: U is "up" on screen, the camera orbits about it ---------------------
  var g = D.gravity, gl = len(g), gHat = gl > 0 ? mul(g, 1 / gl) : [0, 0, 0];
  var PLANES = {
    xy: { n: [0, 0, 1], v: [0, 1, 0] },
    xz: { n: [0, -1, 0], v: [0, 0, 1] },
    yz: { n: [1, 0, 0], v: [0, 0, 1] }
  };
  var U, E1;
  if (D.plane && PLANES[D.plane]) {
    // Planar: look straight at the plane from the side where its axes read (h right, v up);
    // up on screen is against gravity's in-plane part.
    var pl = PLANES[D.plane];
    E1 = pl.n;
    var inPlane = sub(mul(gHat, -1), mul(E1, dot(mul(gHat, -1), E1)));
    U = len(inPlane) > 0.1 ? unit(inPlane) : pl.v;
  } else {
    U = gl > 0 ? mul(gHat, -1) : [0, 0, 1];
    var x = [1, 0, 0], e = sub(x, mul(U, dot(x, U)));
    if (len(e) < 0.1) { x = [0, 1, 0]; e = sub(x, mul(U, dot(x, U))); }
    E1 = unit(e);
  }
  var E2 = cross(U, E1);

  // ---- camera -----------------------------------------------------------------------------
  var FOV = (D.plane ? 24 : 32) * Math.PI / 180;
  var home = {
    target: center,
    dist: R / Math.sin(FOV / 2) * 1.08,
    yaw: D.plane ? 0 : Math.PI / 4,
    pitch: D.plane ? 0 : Math.atan(Math.SQRT1_2)
  };
  var cam = {};
  function resetCamera() { cam.target = home.target.slice(); cam.dist = home.dist; cam.yaw = home.yaw; cam.pitch = home.pitch; }
  resetCamera();
  var W = 0, H = 0, PW = 0, PH = 0, focal = 1, near = 1e-3, eye, fw, rt, upv;
  function setupCamera() {
    var cp = Math.cos(cam.pitch), sp = Math.sin(cam.pitch);
    var dir = add(add(mul(E1, cp * Math.cos(cam.yaw)), mul(E2, cp * Math.sin(cam.yaw))), mul(U, sp));
    eye = add(cam.target, mul(dir, cam.dist));
    fw = mul(dir, -1);
    rt = unit(cross(fw, U));
    upv = cross(rt, fw);
    focal = Math.min(W, H) / 2 / Math.tan(FOV / 2);
    near = cam.dist * 1e-3;
  }
  function cam3(p) { var d = sub(p, eye); return [dot(d, rt), dot(d, upv), dot(d, fw)]; }
  function scr(c) { return [W / 2 + c[0] * focal / c[2], H / 2 - c[1] * focal / c[2], c[2]]; }
  function proj(p) { var c = cam3(p); return c[2] > near ? scr(c) : null; }
  function lerp(a, b, s) { return [a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, a[2] + (b[2] - a[2]) * s]; }
  // The segment a-b on screen, clipped at the near plane; null if behind the camera.
  function seg(a, b) {
    var ca = cam3(a), cb = cam3(b);
    if (ca[2] <= near && cb[2] <= near) return null;
    if (ca[2] <= near) ca = lerp(ca, cb, (near - ca[2]) / (cb[2] - ca[2]) + 1e-9);
    else if (cb[2] <= near) cb = lerp(cb, ca, (near - cb[2]) / (ca[2] - cb[2]) + 1e-9);
    return [scr(ca), scr(cb)];
  }
  function line(a, b) {
    var s = seg(a, b);
    if (!s) return;
    ctx.beginPath(); ctx.moveTo(s[0][0], s[0][1]); ctx.lineTo(s[1][0], s[1][1]); ctx.stroke();
  }
  function text(p, str, dx, dy) { var s = proj(p); if (s) ctx.fillText(str, s[0] + (dx || 0), s[1] + (dy || 0)); }

  // ---- what is drawn ------------------------------------------------------------------
  var C = {
    grid: "#e2e3ea", link: "#5b8fd0", linkEdge: "#27446e", joint: "#ffffff", jointEdge: "#222222",
    axis: "#e69f00", ee: "#9467bd", trace: "#d62728", traceAll: "rgba(214,39,40,0.22)",
    desired: "#17a2b8", base: "#3a3a3a", x: "#d0312d", y: "#1a8a1a", z: "#1f5fd1", g: "#444444"
  };
  var JOINT_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
  function niceStep(x) {
    if (!(x > 0)) return 1;
    var p = Math.pow(10, Math.floor(Math.log(x) / Math.LN10)), m = x / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }
  // Grid: the ground plane through the base for a spatial arm, the arm's plane for a planar one.
  var GA, GB, G0;
  if (D.plane) { GA = E2; GB = U; G0 = mul(E1, dot(center, E1)); } else { GA = E1; GB = E2; G0 = [0, 0, 0]; }
  var gridStep = niceStep(R / 4);
  var ga0 = Math.floor((dot(center, GA) - 1.25 * R) / gridStep) * gridStep;
  var ga1 = Math.ceil((dot(center, GA) + 1.25 * R) / gridStep) * gridStep;
  var gb0 = Math.floor((dot(center, GB) - 1.25 * R) / gridStep) * gridStep;
  var gb1 = Math.ceil((dot(center, GB) + 1.25 * R) / gridStep) * gridStep;
  function gp(a, b) { return add(G0, add(mul(GA, a), mul(GB, b))); }
  function drawGrid() {
    ctx.strokeStyle = C.grid; ctx.lineWidth = 1; ctx.setLineDash([]);
    for (var a = ga0; a <= ga1 + 1e-9 * gridStep; a += gridStep) line(gp(a, gb0), gp(a, gb1));
    for (var b = gb0; b <= gb1 + 1e-9 * gridStep; b += gridStep) line(gp(ga0, b), gp(ga1, b));
  }
  function drawBase() {
    // A plate in the grid plane around the base, and the base origin.
    var r = 0.07 * R, first = true;
    ctx.beginPath();
    for (var i = 0; i <= 32; i++) {
      var a = i / 32 * 2 * Math.PI;
      var s = proj(add(mul(GA, r * Math.cos(a)), mul(GB, r * Math.sin(a))));
      if (!s) continue;
      if (first) { ctx.moveTo(s[0], s[1]); first = false; } else ctx.lineTo(s[0], s[1]);
    }
    ctx.fillStyle = "rgba(58,58,58,0.28)"; ctx.fill();
    ctx.strokeStyle = C.base; ctx.lineWidth = 1.2; ctx.stroke();
  }
  function arrow(a, b, color, width) {
    var s = seg(a, b);
    if (!s) return;
    var x0 = s[0][0], y0 = s[0][1], x1 = s[1][0], y1 = s[1][1];
    var dx = x1 - x0, dy = y1 - y0, l = Math.sqrt(dx * dx + dy * dy);
    ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = width; ctx.setLineDash([]);
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
    if (l < 2) return;
    var ux = dx / l, uy = dy / l, h = Math.min(10, 0.4 * l);
    ctx.beginPath();
    ctx.moveTo(x1 + ux * 2, y1 + uy * 2);
    ctx.lineTo(x1 - ux * h - uy * h * 0.45, y1 - uy * h + ux * h * 0.45);
    ctx.lineTo(x1 - ux * h + uy * h * 0.45, y1 - uy * h - ux * h * 0.45);
    ctx.closePath(); ctx.fill();
  }
  function drawWorldAxes() {
    var L = 0.22 * R, o = [0, 0, 0];
    ctx.font = "bold 12px sans-serif"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
    var names = ["x", "y", "z"], cols = [C.x, C.y, C.z];
    for (var a = 0; a < 3; a++) {
      var d = [0, 0, 0]; d[a] = L;
      arrow(o, d, cols[a], 2);
      ctx.fillStyle = cols[a];
      text(mul(d, 1.18), names[a]);
    }
  }
  // A compass in the lower left corner: the world axes and gravity, as the camera sees them.
  function drawGizmo() {
    var cx = 52, cy = H - 52, s = 30;
    function sd(d) { return [cx + dot(d, rt) * s, cy - dot(d, upv) * s]; }
    ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.strokeStyle = "#d4d4d4"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.arc(cx, cy, 44, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    ctx.font = "bold 11px sans-serif"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
    var names = ["x", "y", "z"], cols = [C.x, C.y, C.z];
    for (var a = 0; a < 3; a++) {
      var d = [0, 0, 0]; d[a] = 1;
      var p = sd(d);
      ctx.strokeStyle = cols[a]; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(p[0], p[1]); ctx.stroke();
      ctx.fillStyle = cols[a];
      var q = sd(mul(d, 1.3)); ctx.fillText(names[a], q[0], q[1]);
    }
    if (gl > 0) {
      // Gravity: a bold arrow beside the compass.
      var bx = cx + 70, by = cy;
      var t = [bx + dot(gHat, rt) * 30, by - dot(gHat, upv) * 30];
      var b0 = [bx - dot(gHat, rt) * 10, by + dot(gHat, upv) * 10];
      ctx.strokeStyle = C.g; ctx.fillStyle = C.g; ctx.lineWidth = 3;
      ctx.beginPath(); ctx.moveTo(b0[0], b0[1]); ctx.lineTo(t[0], t[1]); ctx.stroke();
      var dx = t[0] - b0[0], dy = t[1] - b0[1], l = Math.sqrt(dx * dx + dy * dy);
      if (l > 3) {
        var ux = dx / l, uy = dy / l;
        ctx.beginPath(); ctx.moveTo(t[0] + ux * 3, t[1] + uy * 3);
        ctx.lineTo(t[0] - ux * 9 - uy * 5, t[1] - uy * 9 + ux * 5);
        ctx.lineTo(t[0] - ux * 9 + uy * 5, t[1] - uy * 9 - ux * 5); ctx.closePath(); ctx.fill();
      }
      ctx.font = "12px sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "middle";
      ctx.fillText("g = " + (Math.round(gl * 100) / 100) + " m/s\u00b2", bx + 24, by);
    } else {
      ctx.fillStyle = C.g; ctx.font = "12px sans-serif"; ctx.textAlign = "left";
      ctx.fillText("g = 0", cx + 54, cy);
    }
  }
  function polyline(pts, from, to) {
    ctx.beginPath();
    var open = false;
    for (var i = from; i <= to; i++) {
      var c = cam3(pts[i]);
      if (c[2] > near) {
        var s = scr(c);
        if (open) ctx.lineTo(s[0], s[1]); else { ctx.moveTo(s[0], s[1]); open = true; }
      } else open = false;
    }
    ctx.stroke();
  }
  function drawPaths(f) {
    ctx.lineJoin = "round"; ctx.lineCap = "round";
    if (desP) {
      ctx.strokeStyle = C.desired; ctx.lineWidth = 2; ctx.setLineDash([7, 5]);
      polyline(desP, 0, F - 1);
      ctx.setLineDash([]);
    }
    ctx.strokeStyle = C.traceAll; ctx.lineWidth = 1.5;
    polyline(eeP, 0, F - 1);
    if (f > 0) { ctx.strokeStyle = C.trace; ctx.lineWidth = 2.2; polyline(eeP, 0, f); }
  }
  var last = { ee: null, base: null };
  function drawArm(f) {
    var items = [], P = [], i;
    for (i = 0; i <= N; i++) P.push(pt(f, i));
    var linkR = 0.02 * R;
    for (i = 0; i < N; i++) {
      if (len(sub(P[i + 1], P[i])) < 1e-9) continue;
      (function (a, b) {
        var s = seg(a, b);
        if (!s) return;
        var z = (s[0][2] + s[1][2]) / 2;
        items.push({ z: z + 1e-9 * R, draw: function () {
          var w = clamp(linkR * focal / z, 3, 34);
          ctx.lineCap = "round"; ctx.setLineDash([]);
          ctx.strokeStyle = C.linkEdge; ctx.lineWidth = w + 2.5;
          ctx.beginPath(); ctx.moveTo(s[0][0], s[0][1]); ctx.lineTo(s[1][0], s[1][1]); ctx.stroke();
          ctx.strokeStyle = C.link; ctx.lineWidth = w;
          ctx.beginPath(); ctx.moveTo(s[0][0], s[0][1]); ctx.lineTo(s[1][0], s[1][1]); ctx.stroke();
        } });
      })(P[i], P[i + 1]);
    }
    if (D.axes) {
      var La = 0.11 * R;
      for (i = 0; i < N; i++) {
        (function (j) {
          var o = P[D.joints[j].axis_at], d = axisDir(f, j);
          var s = seg(sub(o, mul(d, La)), add(o, mul(d, La)));
          if (!s) return;
          var dx = s[1][0] - s[0][0], dy = s[1][1] - s[0][1];
          var endOn = dx * dx + dy * dy < 14 * 14, so = proj(o);
          items.push({ z: Math.min(s[0][2], s[1][2]), draw: function () {
            ctx.strokeStyle = C.axis; ctx.lineWidth = 3; ctx.lineCap = "butt";
            ctx.setLineDash(D.joints[j].prismatic ? [5, 3] : []);
            ctx.beginPath(); ctx.moveTo(s[0][0], s[0][1]); ctx.lineTo(s[1][0], s[1][1]); ctx.stroke();
            ctx.setLineDash([]);
          } });
          // An axis seen end-on: a ring around it.
          if (endOn && so) items.push({ z: so[2] - 3e-6 * R, draw: function () {
            ctx.strokeStyle = C.axis; ctx.lineWidth = 2.5; ctx.setLineDash([]);
            ctx.beginPath(); ctx.arc(so[0], so[1], 10, 0, 2 * Math.PI); ctx.stroke();
          } });
        })(i);
      }
    }
    for (i = 1; i < N; i++) {
      (function (p) {
        var s = proj(p);
        if (!s) return;
        items.push({ z: s[2] - 1e-6 * R, draw: function () {
          var r = clamp(1.1 * linkR * focal / s[2], 3, 20);
          ctx.fillStyle = C.joint; ctx.strokeStyle = C.jointEdge; ctx.lineWidth = 1.8;
          ctx.beginPath(); ctx.arc(s[0], s[1], r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
        } });
      })(P[i]);
    }
    var se = proj(P[N]);
    last.ee = se;
    if (desP) {
      var sd = proj(desP[f]);
      if (sd) items.push({ z: sd[2], draw: function () {
        ctx.strokeStyle = C.desired; ctx.lineWidth = 2.5;
        ctx.beginPath(); ctx.arc(sd[0], sd[1], 8, 0, 2 * Math.PI); ctx.stroke();
      } });
    }
    var sb = proj(P[0]);
    last.base = sb;
    if (sb) items.push({ z: sb[2], draw: function () {
      ctx.fillStyle = C.base;
      ctx.fillRect(sb[0] - 6, sb[1] - 6, 12, 12);
    } });
    items.sort(function (a, b) { return b.z - a.z; });
    for (i = 0; i < items.length; i++) items[i].draw();
    // The end effector on top of everything.
    if (se) {
      ctx.fillStyle = C.ee; ctx.strokeStyle = "#3d2459"; ctx.lineWidth = 1.5; ctx.setLineDash([]);
      ctx.beginPath(); ctx.arc(se[0], se[1], 7, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
  }

  // ---- on-screen values ---------------------------------------------------------------
  function pad(s, n) { while (s.length < n) s = " " + s; return s; }
  var nameWidth = 0;
  for (var j0 = 0; j0 < N; j0++) nameWidth = Math.max(nameWidth, D.joints[j0].name.length);
  function fmtT(t) { return t.toFixed(3); }
  function hudText(f) {
    var lines = ["t = " + fmtT(D.t[f]) + " s  (frame " + (f + 1) + " of " + F + ")"];
    for (var j = 0; j < N; j++) {
      var q = D.q[f][j], jn = D.joints[j], name = jn.name;
      while (name.length < nameWidth) name += " ";
      lines.push(jn.prismatic
        ? name + " " + pad(q.toFixed(4), 9) + " m"
        : name + " " + pad((q * 180 / Math.PI).toFixed(2), 8) + "\u00b0 " + pad(q.toFixed(4), 8) + " rad");
    }
    return lines.join("\n");
  }
  (function buildKey() {
    var key = el("key");
    function row(color, label, dashed) {
      var d = document.createElement("div"), i = document.createElement("i");
      i.style.borderTopColor = color;
      if (dashed) i.style.borderTopStyle = "dashed";
      d.appendChild(i); d.appendChild(document.createTextNode(label)); key.appendChild(d);
    }
    row(C.link, "links (through the link frames' origins)");
    if (D.axes) row(C.axis, "joint axes" + (D.joints.some(function (j) { return j.prismatic; }) ? " (dashed: prismatic)" : ""));
    row(C.ee, "end effector");
    row(C.trace, "end-effector trace");
    if (desP) row(C.desired, "desired path", true);
    row(C.grid, "grid " + (Math.round(gridStep * 1e4) / 1e4) + " m");
  })();

  // ---- joint plot -----------------------------------------------------------------------
  var PM = { l: 58, r: 14, t: 10, b: 24 };
  var t0 = D.t[0], t1 = D.t[F - 1], qlo = Infinity, qhi = -Infinity;
  for (var f2 = 0; f2 < F; f2++) for (var j2 = 0; j2 < N; j2++) { qlo = Math.min(qlo, D.q[f2][j2]); qhi = Math.max(qhi, D.q[f2][j2]); }
  if (!(qhi - qlo > 1e-9)) { qlo -= 1; qhi += 1; } else { var m = 0.06 * (qhi - qlo); qlo -= m; qhi += m; }
  var anyRev = D.joints.some(function (j) { return !j.prismatic; }), anyPri = D.joints.some(function (j) { return j.prismatic; });
  var qUnit = anyRev && anyPri ? "rad | m" : anyPri ? "m" : "rad";
  function tx(t) { return PM.l + (t1 > t0 ? (t - t0) / (t1 - t0) : 0) * (PW - PM.l - PM.r); }
  function qy(q) { return PH - PM.b - (q - qlo) / (qhi - qlo) * (PH - PM.t - PM.b); }
  var plotCache = null;
  function buildPlot() {
    if (!(PW > 0 && PH > 0)) return;
    var dpr = window.devicePixelRatio || 1;
    plotCache = document.createElement("canvas");
    plotCache.width = Math.round(PW * dpr); plotCache.height = Math.round(PH * dpr);
    var c = plotCache.getContext("2d");
    c.setTransform(dpr, 0, 0, dpr, 0, 0);
    c.fillStyle = "#ffffff"; c.fillRect(0, 0, PW, PH);
    c.font = "11px sans-serif"; c.fillStyle = "#333"; c.strokeStyle = "#e4e4e4"; c.lineWidth = 1;
    var ys = niceStep((qhi - qlo) / 4), y;
    c.textAlign = "right"; c.textBaseline = "middle";
    for (y = Math.ceil(qlo / ys) * ys; y <= qhi; y += ys) {
      var py = Math.round(qy(y)) + 0.5;
      c.beginPath(); c.moveTo(PM.l, py); c.lineTo(PW - PM.r, py); c.stroke();
      c.fillText(String(+(Math.round(y / ys) * ys).toPrecision(6)), PM.l - 5, py);
    }
    var xs = niceStep((t1 - t0) / 8 || 1), t;
    c.textAlign = "center"; c.textBaseline = "top";
    for (t = Math.ceil(t0 / xs) * xs; t <= t1 + 1e-9; t += xs) {
      var px = Math.round(tx(t)) + 0.5;
      c.beginPath(); c.moveTo(px, PM.t); c.lineTo(px, PH - PM.b); c.stroke();
      c.fillText(String(+t.toPrecision(6)), px, PH - PM.b + 4);
    }
    c.save(); c.translate(12, (PH - PM.b + PM.t) / 2); c.rotate(-Math.PI / 2);
    c.textAlign = "center"; c.textBaseline = "middle"; c.fillText(qUnit, 0, 0); c.restore();
    c.textAlign = "left"; c.textBaseline = "top"; c.fillText("t [s]", 4, PH - PM.b + 4);
    c.strokeStyle = "#888"; c.strokeRect(PM.l + 0.5, PM.t + 0.5, PW - PM.l - PM.r - 1, PH - PM.t - PM.b - 1);
    c.lineWidth = 1.6; c.lineJoin = "round";
    for (var j = 0; j < N; j++) {
      c.strokeStyle = JOINT_COLORS[j % JOINT_COLORS.length];
      c.beginPath();
      for (var f = 0; f < F; f++) { var X = tx(D.t[f]), Y = qy(D.q[f][j]); if (f) c.lineTo(X, Y); else c.moveTo(X, Y); }
      c.stroke();
    }
    // Legend, top right.
    c.font = "11px sans-serif"; c.textBaseline = "middle"; c.textAlign = "left";
    var widths = D.joints.map(function (j) { return c.measureText(j.name).width + 26; });
    var total = widths.reduce(function (a, b) { return a + b; }, 0);
    var lx = PW - PM.r - 8 - total, ly = PM.t + 11;
    c.fillStyle = "rgba(255,255,255,0.9)"; c.fillRect(lx - 6, ly - 8, total + 8, 16);
    for (var k = 0; k < N; k++) {
      c.strokeStyle = JOINT_COLORS[k % JOINT_COLORS.length]; c.lineWidth = 2.5;
      c.beginPath(); c.moveTo(lx, ly); c.lineTo(lx + 14, ly); c.stroke();
      c.fillStyle = "#222"; c.fillText(D.joints[k].name, lx + 18, ly);
      lx += widths[k];
    }
  }
  function drawPlot(f) {
    if (!plotCache) return;
    pctx.setTransform(1, 0, 0, 1, 0, 0);
    pctx.clearRect(0, 0, pc.width, pc.height);
    pctx.drawImage(plotCache, 0, 0);
    var dpr = window.devicePixelRatio || 1;
    pctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    var x = tx(D.t[f]);
    pctx.strokeStyle = "#111"; pctx.lineWidth = 1;
    pctx.beginPath(); pctx.moveTo(x, PM.t); pctx.lineTo(x, PH - PM.b); pctx.stroke();
    for (var j = 0; j < N; j++) {
      pctx.fillStyle = JOINT_COLORS[j % JOINT_COLORS.length];
      pctx.beginPath(); pctx.arc(x, qy(D.q[f][j]), 3.5, 0, 2 * Math.PI); pctx.fill();
    }
  }

  // ---- frame, playback ----------------------------------------------------------------
  var frame = 0, playing = false, simT = t0, lastTs = null;
  function nearest(t) {
    var a = 0, b = F - 1;
    if (!(t > D.t[0])) return 0;
    if (t >= D.t[b]) return b;
    while (b - a > 1) { var m = (a + b) >> 1; if (D.t[m] <= t) a = m; else b = m; }
    return t - D.t[a] <= D.t[b] - t ? a : b;
  }
  function draw() {
    if (!(W > 0 && H > 0)) return;
    setupCamera();
    ctx.clearRect(0, 0, W, H);
    drawGrid();
    drawBase();
    drawWorldAxes();
    drawPaths(frame);
    drawArm(frame);
    drawGizmo();
    hud.textContent = hudText(frame);
    timeEl.textContent = "t = " + D.t[frame].toFixed(2) + " / " + t1.toFixed(2) + " s";
    drawPlot(frame);
    var r = cv.getBoundingClientRect();
    function page(s) { return s ? (s[0] + r.left + window.scrollX).toFixed(1) + "," + (s[1] + r.top + window.scrollY).toFixed(1) : ""; }
    state.setAttribute("data-frame", String(frame));
    state.setAttribute("data-t", String(D.t[frame]));
    state.setAttribute("data-playing", String(playing));
    state.setAttribute("data-ee", page(last.ee));
    state.setAttribute("data-base", page(last.base));
    state.setAttribute("data-ready", "1");
  }
  function setFrame(f) { frame = clamp(f, 0, F - 1); simT = D.t[frame]; slider.value = String(frame); draw(); }
  function showPlaying() {
    playBtn.textContent = playing ? "\u275a\u275a Pause" : "\u25b6 Play";
    state.setAttribute("data-playing", String(playing));
  }
  function pause() { playing = false; showPlaying(); }
  function tick(ts) {
    if (!playing) return;
    if (lastTs !== null) simT += (ts - lastTs) / 1000 * parseFloat(speedSel.value);
    lastTs = ts;
    if (simT >= t1) { frame = F - 1; playing = false; showPlaying(); } else frame = nearest(simT);
    slider.value = String(frame);
    draw();
    if (playing) window.requestAnimationFrame(tick);
  }
  function play() {
    if (F < 2) return;
    if (frame >= F - 1) frame = 0;
    simT = D.t[frame]; lastTs = null; playing = true; showPlaying();
    window.requestAnimationFrame(tick);
  }
  playBtn.addEventListener("click", function () { if (playing) pause(); else play(); });
  slider.max = String(F - 1);
  slider.addEventListener("input", function () { pause(); setFrame(parseInt(slider.value, 10) || 0); });
  el("reset").addEventListener("click", function () { resetCamera(); draw(); });
  document.addEventListener("keydown", function (e) {
    var tag = e.target && e.target.tagName;
    if (tag === "INPUT" || tag === "SELECT" || tag === "BUTTON") return;
    if (e.key === " ") { e.preventDefault(); if (playing) pause(); else play(); }
    else if (e.key === "ArrowRight") { pause(); setFrame(frame + 1); }
    else if (e.key === "ArrowLeft") { pause(); setFrame(frame - 1); }
  });

  // ---- mouse: orbit, pan, zoom ------------------------------------------------------------
  var drag = null;
  // Pointer capture keeps a drag going outside the element; it can fail (the pointer is
  // already gone), which only loses that convenience.
  function capture(elem, e) { try { elem.setPointerCapture(e.pointerId); } catch (_) { /* no capture */ } }
  cv.addEventListener("pointerdown", function (e) {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 1 || e.button === 2 };
    capture(cv, e);
    cv.classList.add("dragging");
    e.preventDefault();
  });
  cv.addEventListener("pointermove", function (e) {
    if (!drag) return;
    var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      var k = cam.dist * Math.tan(FOV / 2) / (Math.min(W, H) / 2);
      cam.target = add(cam.target, add(mul(rt, -dx * k), mul(upv, dy * k)));
    } else {
      cam.yaw -= dx * 0.008;
      cam.pitch = clamp(cam.pitch + dy * 0.008, -1.55, 1.55);
    }
    draw();
  });
  function endDrag() { drag = null; cv.classList.remove("dragging"); }
  cv.addEventListener("pointerup", endDrag);
  cv.addEventListener("pointercancel", endDrag);
  cv.addEventListener("wheel", function (e) {
    e.preventDefault();
    var dy = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaMode === 2 ? e.deltaY * 400 : e.deltaY;
    cam.dist = clamp(cam.dist * Math.exp(dy * 0.0015), home.dist * 0.02, home.dist * 50);
    draw();
  }, { passive: false });
  cv.addEventListener("dblclick", function () { resetCamera(); draw(); });
  cv.addEventListener("contextmenu", function (e) { e.preventDefault(); });
  function seekPlot(e) {
    var r = pc.getBoundingClientRect(), x = e.clientX - r.left;
    var t = t0 + (x - PM.l) / Math.max(1, PW - PM.l - PM.r) * (t1 - t0);
    pause(); setFrame(nearest(t));
  }
  var plotDrag = false;
  pc.addEventListener("pointerdown", function (e) { plotDrag = true; capture(pc, e); seekPlot(e); });
  pc.addEventListener("pointermove", function (e) { if (plotDrag) seekPlot(e); });
  pc.addEventListener("pointerup", function () { plotDrag = false; });

  // ---- size, fragment, start --------------------------------------------------------------
  function resize() {
    var dpr = window.devicePixelRatio || 1, r = cv.getBoundingClientRect(), p = pc.getBoundingClientRect();
    W = r.width; H = r.height; PW = p.width; PH = p.height;
    cv.width = Math.max(1, Math.round(W * dpr)); cv.height = Math.max(1, Math.round(H * dpr));
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    pc.width = Math.max(1, Math.round(PW * dpr)); pc.height = Math.max(1, Math.round(PH * dpr));
    buildPlot();
    draw();
  }
  window.addEventListener("resize", resize);
  // arm.html#t=2.5: paused at the sample nearest to t = 2.5 s.
  function fromHash() {
    var m = /(?:^#|[&;])t=([^&;]*)/.exec(window.location.hash || "");
    if (!m) return false;
    var t = parseFloat(decodeURIComponent(m[1]));
    if (!isFinite(t)) return false;
    pause();
    setFrame(nearest(t));
    return true;
  }
  window.addEventListener("hashchange", fromHash);
  resize();
  if (!fromHash()) play();
})();
