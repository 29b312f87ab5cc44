// kviewer's HTML scene viewer: WebGL 2, no library, nothing fetched.
//
// Reads the scene that kviewer/scene/html.py wrote into the element #kviewer-scene:
// surfaces on a structured grid (points float32, per-vertex colours uint8 RGB or one
// colour, opacity, flat or smooth shading) and polylines (points float32, lengths),
// and the camera kviewer's KScene fitted. Draws the surfaces with a headlight, two-sided,
// pushed back in depth (polygon offset) so that the lines on them show whole, the lines
// as screen-space quads of their width in CSS pixels, translucent surfaces last.
// Mouse: drag rotates about the focal point, shift-drag or right-drag pans, the wheel
// zooms; touch: one finger rotates, two pinch; double-click or R resets the view.
"use strict";
(function () {
  const scene = JSON.parse(document.getElementById("kviewer-scene").textContent);
  const canvas = document.getElementById("kviewer-canvas");
  const status = document.body;

  function fail(message) {
    const box = document.getElementById("kviewer-error");
    box.textContent = message;
    box.hidden = false;
    status.dataset.kviewer = "failed";
  }

  const gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    fail("This browser cannot show the 3D scene (WebGL 2 is off or missing).");
    return;
  }

  function bytes(b64) {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out;
  }
  const floats = (b64) => new Float32Array(bytes(b64).buffer);

  // --- shaders ------------------------------------------------------------------
  const SURFACE_VS = `#version 300 es
    in vec3 aPos; in vec3 aNormal; in vec3 aColor;
    uniform mat4 uView, uProj;
    out vec3 vPos; out vec3 vNormal; out vec3 vColor;
    void main() {
      vec4 p = uView * vec4(aPos, 1.0);
      vPos = p.xyz; vNormal = mat3(uView) * aNormal; vColor = aColor;
      gl_Position = uProj * p;
    }`;
  const SURFACE_FS = `#version 300 es
    precision highp float;
    in vec3 vPos; in vec3 vNormal; in vec3 vColor;
    uniform float uFlat, uOpacity, uAmbient, uDiffuse, uSpecular, uPower;
    out vec4 outColor;
    void main() {
      vec3 n = uFlat > 0.5 ? cross(dFdx(vPos), dFdy(vPos)) : vNormal;
      n = length(n) > 0.0 ? normalize(n) : vec3(0.0, 0.0, 1.0);
      vec3 v = normalize(-vPos);
      if (dot(n, v) < 0.0) n = -n;  // two-sided: both faces lit
      float d = max(dot(n, v), 0.0);  // a headlight: the light is at the eye
      float s = uSpecular * pow(max(d, 0.0), uPower);
      outColor = vec4(vColor * (uAmbient + uDiffuse * d) + vec3(s), uOpacity);
    }`;
  const LINE_VS = `#version 300 es
    in vec3 aPos; in vec3 aOther; in float aSide;
    uniform mat4 uView, uProj; uniform vec2 uViewport; uniform float uWidth;
    void main() {
      vec4 a = uProj * uView * vec4(aPos, 1.0);
      vec4 b = uProj * uView * vec4(aOther, 1.0);
      vec2 half_ = 0.5 * uViewport;
      vec2 d = (b.xy / b.w - a.xy / a.w) * half_;
      float len = length(d);
      vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
      vec2 off = vec2(-dir.y, dir.x) * aSide * 0.5 * uWidth / half_;
      gl_Position = vec4(a.xy + off * a.w, a.z, a.w);
    }`;
  const LINE_FS = `#version 300 es
    precision highp float;
    uniform vec3 uColor; uniform float uOpacity;
    out vec4 outColor;
    void main() { outColor = vec4(uColor, uOpacity); }`;

  function program(vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const sh = gl.createShader(type);
      gl.shaderSource(sh, src);
      gl.compileShader(sh);
      if (!gl.getShaderParameter(sh, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(sh));
      gl.attachShader(p, sh);
    }
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    const loc = { p };
    const n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
    for (let i = 0; i < n; i++) {
      const name = gl.getActiveUniform(p, i).name;
      loc[name] = gl.getUniformLocation(p, name);
    }
    for (const name of ["aPos", "aNormal", "aColor", "aOther", "aSide"]) {
      loc[name] = gl.getAttribLocation(p, name);
    }
    return loc;
  }

  function buffer(attr, data, size) {
    if (attr < 0) return;
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(attr);
    const normalised = data instanceof Uint8Array;
    gl.vertexAttribPointer(attr, size, normalised ? gl.UNSIGNED_BYTE : gl.FLOAT, normalised, 0, 0);
  }

  // --- meshes ---------------------------------------------------------------------
  // A grid of nx x ny vertices, vertex k = i + nx j: two triangles a cell, and
  // per-vertex normals from central differences along i and j (one-sided at the edges).
  function gridMesh(m, prog) {
    const [nx, ny] = m.dims;
    const P = floats(m.points);
    const idx = new Uint32Array(6 * (nx - 1) * (ny - 1));
    let t = 0;
    for (let j = 0; j + 1 < ny; j++) {
      for (let i = 0; i + 1 < nx; i++) {
        const k = i + nx * j;
        idx.set([k, k + 1, k + nx + 1, k, k + nx + 1, k + nx], t);
        t += 6;
      }
    }
    const N = new Float32Array(P.length);
    for (let j = 0; j < ny; j++) {
      for (let i = 0; i < nx; i++) {
        const k = i + nx * j;
        const i0 = i > 0 ? k - 1 : k, i1 = i + 1 < nx ? k + 1 : k;
        const j0 = j > 0 ? k - nx : k, j1 = j + 1 < ny ? k + nx : k;
        const u = [0, 1, 2].map((c) => P[3 * i1 + c] - P[3 * i0 + c]);
        const v = [0, 1, 2].map((c) => P[3 * j1 + c] - P[3 * j0 + c]);
        N[3 * k] = u[1] * v[2] - u[2] * v[1];
        N[3 * k + 1] = u[2] * v[0] - u[0] * v[2];
        N[3 * k + 2] = u[0] * v[1] - u[1] * v[0];
      }
    }
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    buffer(prog.aPos, P, 3);
    buffer(prog.aNormal, N, 3);
    if (m.colors) buffer(prog.aColor, bytes(m.colors), 3);
    const ib = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    return { m, vao, count: idx.length, points: P };
  }

  // Polylines: each segment (p, q) a quad of 4 vertices (p, q, +1) (p, q, -1)
  // (q, p, -1) (q, p, +1): the sign flips with the direction seen from each end.
  function lineMesh(m, prog) {
    const P = floats(m.points);
    let segs = 0;
    for (const len of m.lengths) segs += Math.max(0, len - 1);
    const pos = new Float32Array(12 * segs), other = new Float32Array(12 * segs);
    const side = new Float32Array(4 * segs), idx = new Uint32Array(6 * segs);
    let start = 0, s = 0;
    for (const len of m.lengths) {
      for (let a = start; a + 1 < start + len; a++, s++) {
        const b = a + 1;
        const ends = [[a, b, 1], [a, b, -1], [b, a, -1], [b, a, 1]];
        ends.forEach(([p, q, sg], e) => {
          for (let c = 0; c < 3; c++) {
            pos[12 * s + 3 * e + c] = P[3 * p + c];
            other[12 * s + 3 * e + c] = P[3 * q + c];
          }
          side[4 * s + e] = sg;
        });
        const v = 4 * s;
        idx.set([v, v + 1, v + 3, v, v + 3, v + 2], 6 * s);
      }
      start += len;
    }
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    buffer(prog.aPos, pos, 3);
    buffer(prog.aOther, other, 3);
    buffer(prog.aSide, side, 1);
    const ib = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
    return { m, vao, count: idx.length, points: P };
  }

  let surfaceProg, lineProg;
  const surfaces = [], lines = [];
  try {
    surfaceProg = program(SURFACE_VS, SURFACE_FS);
    lineProg = program(LINE_VS, LINE_FS);
    for (const m of scene.meshes) {
      if (m.kind === "grid") surfaces.push(gridMesh(m, surfaceProg));
      else lines.push(lineMesh(m, lineProg));
    }
  } catch (err) {
    fail("The 3D scene could not be set up: " + err.message);
    return;
  }

  // --- camera ---------------------------------------------------------------------
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [
    a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0],
  ];
  const unit = (a) => mul(a, 1 / Math.hypot(a[0], a[1], a[2]));

  // the bounding sphere of everything, for the clipping planes
  let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const mesh of surfaces.concat(lines)) {
    const P = mesh.points;
    for (let k = 0; k < P.length; k += 3) {
      for (let c = 0; c < 3; c++) {
        lo[c] = Math.min(lo[c], P[k + c]);
        hi[c] = Math.max(hi[c], P[k + c]);
      }
    }
  }
  const centre = mul(add(lo, hi), 0.5);
  const radius = Math.max(1e-6, 0.5 * Math.hypot(...sub(hi, lo)));

  const cam = {};
  function resetView() {
    const c = scene.camera;
    cam.focal = c.focal.slice();
    const back = sub(c.position, c.focal);
    cam.dist = Math.hypot(...back);
    cam.back = unit(back);
    cam.right = unit(cross(c.up, cam.back));
    cam.up = cross(cam.back, cam.right);
    // fitted by kviewer for c.aspect: a narrower page needs the camera further away
    const aspect = canvas.clientWidth / Math.max(1, canvas.clientHeight);
    if (aspect < c.aspect) cam.dist *= c.aspect / aspect;
    request();
  }

  function rotate(v, axis, angle) {  // Rodrigues
    const cs = Math.cos(angle), sn = Math.sin(angle);
    return add(add(mul(v, cs), mul(cross(axis, v), sn)), mul(axis, dot(axis, v) * (1 - cs)));
  }

  function orbit(dx, dy) {
    const k = Math.PI / Math.max(200, canvas.clientHeight);
    for (const [axis, angle] of [[cam.up, -dx * k], [cam.right, -dy * k]]) {
      const a = axis.slice();
      cam.back = unit(rotate(cam.back, a, angle));
      cam.up = unit(rotate(cam.up, a, angle));
      cam.right = unit(cross(cam.up, cam.back));
    }
    request();
  }

  function pan(dx, dy) {
    const h = 2 * cam.dist * Math.tan((scene.camera.angle * Math.PI) / 360);
    const s = h / Math.max(1, canvas.clientHeight);
    cam.focal = add(cam.focal, add(mul(cam.right, -dx * s), mul(cam.up, dy * s)));
    request();
  }

  function zoom(factor) {
    cam.dist = Math.min(Math.max(cam.dist * factor, 1e-3 * radius), 1e3 * radius);
    request();
  }

  function matrices() {
    const eye = add(cam.focal, mul(cam.back, cam.dist));
    const r = cam.right, u = cam.up, b = cam.back;
    const view = new Float32Array([
      r[0], u[0], b[0], 0, r[1], u[1], b[1], 0, r[2], u[2], b[2], 0,
      -dot(r, eye), -dot(u, eye), -dot(b, eye), 1,
    ]);
    const depth = dot(sub(eye, centre), b);
    const far = depth + 2 * radius;
    const near = Math.max(depth - 2 * radius, far * 1e-4);
    const f = 1 / Math.tan((scene.camera.angle * Math.PI) / 360);
    const aspect = canvas.width / Math.max(1, canvas.height);
    const proj = new Float32Array([
      f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1,
      0, 0, (2 * far * near) / (near - far), 0,
    ]);
    return { view, proj };
  }

  // --- drawing --------------------------------------------------------------------
  const dpr = () => window.devicePixelRatio || 1;
  let pending = false;
  function request() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(draw);
    }
  }

  function drawSurface(s, view, proj) {
    const m = s.m, p = surfaceProg;
    gl.useProgram(p.p);
    gl.uniformMatrix4fv(p.uView, false, view);
    gl.uniformMatrix4fv(p.uProj, false, proj);
    gl.uniform1f(p.uFlat, m.shading === "flat" ? 1 : 0);
    gl.uniform1f(p.uOpacity, m.opacity);
    gl.uniform1f(p.uAmbient, m.light[0]);
    gl.uniform1f(p.uDiffuse, m.light[1]);
    gl.uniform1f(p.uSpecular, m.light[2]);
    gl.uniform1f(p.uPower, m.light[3]);
    gl.bindVertexArray(s.vao);
    if (!m.colors) {
      gl.disableVertexAttribArray(p.aColor);
      gl.vertexAttrib3f(p.aColor, ...m.color);
    }
    // a translucent surface (the smooth one) goes 16x further back in depth units: it
    // bulges a hair in front of its net's flat quads (about 1e-4 of the surface's size,
    // under a pixel), and there the headlight's highlight won the depth test cell by cell
    // (white specks); where it is really in front (a coarse net) it still shows
    gl.polygonOffset(m.push, (m.opacity < 1 ? 64 : 4) * m.push);
    gl.drawElements(gl.TRIANGLES, s.count, gl.UNSIGNED_INT, 0);
  }

  function drawLines(l, view, proj) {
    const m = l.m, p = lineProg;
    gl.useProgram(p.p);
    gl.uniformMatrix4fv(p.uView, false, view);
    gl.uniformMatrix4fv(p.uProj, false, proj);
    gl.uniform2f(p.uViewport, canvas.width, canvas.height);
    gl.uniform1f(p.uWidth, Math.max(1, m.width * dpr()));
    gl.uniform3f(p.uColor, ...m.color);
    gl.uniform1f(p.uOpacity, m.opacity);
    gl.bindVertexArray(l.vao);
    gl.drawElements(gl.TRIANGLES, l.count, gl.UNSIGNED_INT, 0);
  }

  function draw() {
    pending = false;
    const w = Math.round(canvas.clientWidth * dpr()), h = Math.round(canvas.clientHeight * dpr());
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    gl.viewport(0, 0, w, h);
    gl.clearColor(...scene.background, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    const { view, proj } = matrices();
    const opaque = (x) => x.m.opacity >= 1;
    gl.disable(gl.BLEND);
    gl.depthMask(true);
    gl.enable(gl.POLYGON_OFFSET_FILL);
    surfaces.filter(opaque).forEach((s) => drawSurface(s, view, proj));
    gl.disable(gl.POLYGON_OFFSET_FILL);
    lines.filter(opaque).forEach((l) => drawLines(l, view, proj));
    // translucent last, over what is opaque, without writing depth
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.depthMask(false);
    gl.enable(gl.POLYGON_OFFSET_FILL);
    surfaces.filter((x) => !opaque(x)).forEach((s) => drawSurface(s, view, proj));
    gl.disable(gl.POLYGON_OFFSET_FILL);
    lines.filter((x) => !opaque(x)).forEach((l) => drawLines(l, view, proj));
    gl.depthMask(true);
    placeLabels(view, proj);
    status.dataset.kviewer = "drawn";
  }

  // the stage labels F0, F1, ... of a chain shown together, at their 3D points
  const labelBox = document.getElementById("kviewer-labels");
  const labels = (scene.labels || []).map((lab) => {
    const el = document.createElement("div");
    el.className = "kviewer-label";
    el.textContent = lab.text;
    labelBox.appendChild(el);
    return { el, at: lab.at };
  });
  function placeLabels(view, proj) {
    for (const { el, at } of labels) {
      const q = [0, 1, 2, 3].map((r) => {
        let v = 0;
        for (let c = 0; c < 4; c++) {
          let e = 0;
          for (let k = 0; k < 4; k++) e += proj[4 * k + r] * view[4 * c + k];
          v += e * (c < 3 ? at[c] : 1);
        }
        return v;
      });
      const visible = q[3] > 0;
      el.hidden = !visible;
      if (visible) {
        el.style.left = `${((q[0] / q[3] + 1) / 2) * canvas.clientWidth}px`;
        el.style.top = `${((1 - q[1] / q[3]) / 2) * canvas.clientHeight}px`;
      }
    }
  }

  // --- input ----------------------------------------------------------------------
  const pointers = new Map();
  let pinch = 0;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    canvas.setPointerCapture(e.pointerId);
    pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey });
    if (pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      pinch = Math.hypot(a.x - b.x, a.y - b.y);
    }
  });
  canvas.addEventListener("pointermove", (e) => {
    const p = pointers.get(e.pointerId);
    if (!p) return;
    const dx = e.clientX - p.x, dy = e.clientY - p.y;
    p.x = e.clientX;
    p.y = e.clientY;
    if (pointers.size === 2) {
      const [a, b] = [...pointers.values()];
      const d = Math.hypot(a.x - b.x, a.y - b.y);
      if (pinch > 0 && d > 0) zoom(pinch / d);
      pinch = d;
    } else if (p.pan || e.shiftKey) {
      pan(dx, dy);
    } else {
      orbit(dx, dy);
    }
  });
  const up = (e) => {
    pointers.delete(e.pointerId);
    pinch = 0;
  };
  canvas.addEventListener("pointerup", up);
  canvas.addEventListener("pointercancel", up);
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    zoom(Math.exp(0.0015 * e.deltaY * (e.deltaMode === 1 ? 30 : 1)));
  }, { passive: false });
  canvas.addEventListener("dblclick", resetView);
  window.addEventListener("keydown", (e) => {
    if (e.key === "r" || e.key === "R") resetView();
  });
  window.addEventListener("resize", request);
  document.getElementById("kviewer-reset").addEventListener("click", resetView);

  // the session, to open in kviewer: a file made here from the page's own text
  document.getElementById("kviewer-save").addEventListener("click", () => {
    const text = document.getElementById("kviewer-session").textContent;
    const a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([text], { type: "application/json" }));
    a.download = scene.session_name;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  });

  resetView();
})();
