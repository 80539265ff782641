"""The offline web page of ``photonlab show FILE.npz --html OUT.html``.

One self-contained HTML file: the arrays are embedded as base64 (float32 positions, uint8
colours) and a small WebGL 1 program draws them, so the page opens from disk, without a
network or a plug-in, in any current browser. Drag to turn the view about the scene's
centre, use the wheel to zoom, and tick the boxes to show or hide each photon map. The
view can also be set from the address: ``page.html#yaw=30&pitch=10&zoom=1.5`` (degrees,
and a factor on the distance), which the tests use to check that the view responds.

Only NumPy is needed to write the page; the functions here are pure (arrays in, text out).
"""

from __future__ import annotations

import base64
import html
import json

import numpy as np


def _b64(array, dtype):
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def sphere_triangles(center, radius, n_theta=24, n_phi=12):
    """A latitude-longitude tessellation of a sphere: triangles of shape (2·n_theta·n_phi, 3, 3)."""
    theta = np.linspace(0, 2 * np.pi, n_theta + 1)
    phi = np.linspace(0, np.pi, n_phi + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    grid = np.stack([np.sin(p) * np.cos(t), np.cos(p), np.sin(p) * np.sin(t)], axis=-1) * radius + center
    a, b = grid[:-1, :-1], grid[1:, :-1]
    c, d = grid[1:, 1:], grid[:-1, 1:]
    return np.concatenate([np.stack([a, b, c], -2).reshape(-1, 3, 3), np.stack([a, c, d], -2).reshape(-1, 3, 3)])


def surface_buffers(triangles, colors, alpha):
    """Per-vertex positions (3T, 3), flat normals (3T, 3) and RGBA (3T, 4) for WebGL."""
    triangles = np.asarray(triangles, dtype=float).reshape(-1, 3, 3)
    n = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)
    rgba = np.concatenate([np.asarray(colors, dtype=float), np.asarray(alpha, dtype=float)[:, None]], axis=1)
    return (triangles.reshape(-1, 3), np.repeat(n, 3, axis=0), np.repeat(rgba, 3, axis=0))


def page(title, surfaces, layers, segments=(), camera=None, center=(0, 0, 0), radius=1.0,
         background=(0.08, 0.08, 0.1), spheres=()):
    """The page as a string.

    Parameters
    ----------
    title : str
    surfaces : dict
        ``triangles`` (T, 3, 3), ``colors`` (T, 3) in [0, 1], ``alpha`` (T,), and optionally
        ``wall`` (T,) bool: triangles facing the inside of a room, hidden from behind.
    layers : list of dict
        Point sets: ``name``, ``points`` (n, 3), ``colors`` (n, 3) uint8, ``size`` (pixels),
        ``count`` (photons in the map) and ``shown`` (drawn).
    segments : list of dict
        Line sets: ``name``, ``start`` and ``end`` (m, 3), ``color`` (3,).
    camera : dict, optional
        ``position``, ``direction``, ``up`` (3,) and ``fov_deg``: the initial view.
    center, radius :
        The scene's bounding sphere, the centre of turning.
    spheres : iterable of (center, radius, color, alpha)
        Drawn as tessellated triangles with the surfaces.
    """
    tris = [np.asarray(surfaces["triangles"], dtype=float).reshape(-1, 3, 3)]
    walls = [np.asarray(surfaces.get("wall", np.zeros(len(tris[0]), dtype=bool)), dtype=bool)]
    cols = [np.asarray(surfaces["colors"], dtype=float).reshape(-1, 3)]
    alps = [np.asarray(surfaces["alpha"], dtype=float).reshape(-1)]
    for c, r, color, a in spheres:
        t = sphere_triangles(np.asarray(c, dtype=float), float(r))
        tris.append(t)
        cols.append(np.tile(color, (len(t), 1)))
        alps.append(np.full(len(t), a))
        walls.append(np.zeros(len(t), dtype=bool))
    pos, nrm, rgba = surface_buffers(np.concatenate(tris), np.concatenate(cols), np.concatenate(alps))
    wall = np.repeat(np.concatenate(walls), 3)
    opaque = (rgba[:, 3] >= 1) & ~wall

    def group(keep):
        return {"pos": _b64(pos[keep], "<f4"), "nrm": _b64(nrm[keep], "<f4"), "rgba": _b64(rgba[keep], "<f4")}

    data = {
        # Walls face the inside of the room and are culled from behind, so that turning the
        # view to outside the room shows its inside (as the pyvista view does).
        "walls": group(wall), "opaque": group(opaque), "glass": group(~opaque & ~wall),
        "layers": [{"name": L["name"], "count": int(L["count"]), "shown": int(L["shown"]),
                    "size": float(L.get("size", 2.0)), "pos": _b64(L["points"], "<f4"),
                    "rgb": _b64(np.asarray(L["colors"], dtype=np.uint8), "u1")} for L in layers],
        "segments": [{"name": S["name"], "color": [float(c) for c in S["color"]],
                      "pos": _b64(np.stack([np.asarray(S["start"], float), np.asarray(S["end"], float)], 1)
                                  .reshape(-1, 3), "<f4")} for S in segments],
        "center": [float(c) for c in center], "radius": float(radius),
        "camera": None if camera is None else {k: (np.asarray(v, dtype=float).tolist() if k != "fov_deg"
                                                   else float(v)) for k, v in camera.items()},
        "background": [float(c) for c in background],
    }
    payload = json.dumps(data).replace("</", "<\\/")
    return _TEMPLATE.replace("@TITLE@", html.escape(title)).replace("@DATA@", payload)


_TEMPLATE = r"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>@TITLE@</title>
<style>
  html, body { margin: 0; height: 100%; background: #141418; color: #eee; font: 14px sans-serif; overflow: hidden; }
  canvas { display: block; width: 100vw; height: 100vh; cursor: grab; }
  #panel { position: absolute; top: 8px; left: 8px; background: rgba(0,0,0,.55); padding: 8px 10px; border-radius: 4px; }
  #panel label { display: block; margin: 2px 0; }
  #help { opacity: .7; font-size: 12px; margin-top: 4px; }
  #error { position: absolute; top: 40%; width: 100%; text-align: center; font-size: 18px; }
</style>
</head>
<body>
<canvas id="view"></canvas>
<div id="panel"><b>@TITLE@</b><div id="toggles"></div>
<div id="help">drag: turn &middot; wheel: zoom &middot; double-click: reset</div></div>
<div id="error"></div>
<script id="data" type="application/json">@DATA@</script>
<script>
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("data").textContent);
  const canvas = document.getElementById("view");
  const status = document.body.dataset;
  function fail(msg) { document.getElementById("error").textContent = msg; status.error = msg; }
  const gl = canvas.getContext("webgl", {antialias: true, preserveDrawingBuffer: true});
  if (!gl) { fail("This page needs WebGL, which this browser does not offer."); return; }

  function bytes(b64) { const s = atob(b64), a = new Uint8Array(s.length); for (let i = 0; i < s.length; i++) a[i] = s.charCodeAt(i); return a; }
  function f32(b64) { return new Float32Array(bytes(b64).buffer); }
  function buffer(data) { const b = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, b); gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW); return b; }
  function program(vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.linkProgram(p); return p;
  }
  const surf = program(
    "attribute vec3 pos; attribute vec3 nrm; attribute vec4 rgba; uniform mat4 mvp; uniform vec3 eye; varying vec4 c;" +
    "void main() { gl_Position = mvp * vec4(pos, 1.0); float l = abs(dot(nrm, normalize(eye - pos)));" +
    " c = vec4(rgba.rgb * (0.35 + 0.65 * l), rgba.a); }",
    "precision mediump float; varying vec4 c; void main() { gl_FragColor = c; }");
  const pts = program(
    "attribute vec3 pos; attribute vec3 rgb; uniform mat4 mvp; uniform float size; varying vec3 c;" +
    "void main() { gl_Position = mvp * vec4(pos, 1.0); gl_PointSize = size; c = rgb; }",
    "precision mediump float; varying vec3 c; void main() { vec2 d = gl_PointCoord - 0.5;" +
    " if (dot(d, d) > 0.25) discard; gl_FragColor = vec4(c, 1.0); }");

  function mesh(m) { const n = f32(m.pos).length / 3; return n ? {n, pos: buffer(f32(m.pos)), nrm: buffer(f32(m.nrm)), rgba: buffer(f32(m.rgba))} : null; }
  const walls = mesh(D.walls), opaque = mesh(D.opaque), glass = mesh(D.glass);
  const layers = D.layers.map(L => ({name: L.name, label: `${L.name}: ${L.count} photons` + (L.shown < L.count ? ` (${L.shown} drawn)` : ""),
    n: L.shown, size: L.size, pos: buffer(f32(L.pos)), rgb: buffer(bytes(L.rgb)), on: true, line: false}));
  for (const S of D.segments) { const p = f32(S.pos); const c = new Uint8Array(p.length);
    for (let i = 0; i < c.length; i += 3) { c[i] = 255 * S.color[0]; c[i + 1] = 255 * S.color[1]; c[i + 2] = 255 * S.color[2]; }
    layers.push({name: S.name, label: `${S.name}: ${p.length / 6} segments`, n: p.length / 3, pos: buffer(p), rgb: buffer(c), on: true, line: true}); }
  const toggles = document.getElementById("toggles");
  layers.forEach((L, i) => { const lab = document.createElement("label"); const box = document.createElement("input");
    box.type = "checkbox"; box.checked = true; box.id = "layer" + i; box.onchange = () => { L.on = box.checked; draw(); };
    lab.appendChild(box); lab.appendChild(document.createTextNode(" " + L.label)); toggles.appendChild(lab); });

  // The view: turning about the scene's centre, from the scene's camera when it has one.
  const C = D.center, up = D.camera ? D.camera.up : [0, 1, 0];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const unit = a => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
  const U = unit(up);
  let ref = unit(cross(U, [1, 0, 0])); if (Math.hypot(...cross(U, [1, 0, 0])) < 1e-6) ref = unit(cross(U, [0, 0, 1]));
  const R = unit(cross(ref, U));  // (R, U, ref): a frame with U up
  const fov = (D.camera ? D.camera.fov_deg : 40) * Math.PI / 180;
  let home;
  if (D.camera) { const v = sub(D.camera.position, C), dist = Math.hypot(...v), w = unit(v);
    home = {yaw: Math.atan2(dot(w, R), dot(w, ref)), pitch: Math.asin(Math.max(-1, Math.min(1, dot(w, U)))), dist};
  } else home = {yaw: 0.6, pitch: 0.4, dist: 2.2 * D.radius / Math.tan(fov / 2) / 2};
  let view = Object.assign({}, home);
  function fromHash() {
    const h = new URLSearchParams(location.hash.slice(1)); view = Object.assign({}, home);
    if (h.has("yaw")) view.yaw += parseFloat(h.get("yaw")) * Math.PI / 180;
    if (h.has("pitch")) view.pitch += parseFloat(h.get("pitch")) * Math.PI / 180;
    if (h.has("zoom")) view.dist *= parseFloat(h.get("zoom"));
  }
  function matrix() {
    const p = Math.max(-1.55, Math.min(1.55, view.pitch));
    const w = [0, 1, 2].map(i => Math.cos(p) * (Math.cos(view.yaw) * ref[i] + Math.sin(view.yaw) * R[i]) + Math.sin(p) * U[i]);
    const eye = [0, 1, 2].map(i => C[i] + view.dist * w[i]);
    const f = unit(sub(C, eye)), s = unit(cross(f, U)), u = cross(s, f);
    const near = Math.max(view.dist - 2 * D.radius, view.dist * 1e-3), far = view.dist + 2 * D.radius;
    const aspect = canvas.width / canvas.height, t = 1 / Math.tan(fov / 2);
    const P = [t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, 2 * far * near / (near - far), 0];
    const V = [s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, -dot(s, eye), -dot(u, eye), dot(f, eye), 1];
    const M = new Float32Array(16);
    for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) { let v = 0; for (let k = 0; k < 4; k++) v += P[k * 4 + r] * V[c * 4 + k]; M[c * 4 + r] = v; }
    return {M, eye};
  }
  function attrib(prog, name, buf, size, type, norm) {
    const loc = gl.getAttribLocation(prog, name); if (loc < 0) return;
    gl.bindBuffer(gl.ARRAY_BUFFER, buf); gl.enableVertexAttribArray(loc); gl.vertexAttribPointer(loc, size, type, norm, 0, 0);
  }
  function drawMesh(m, M, eye) {
    if (!m) return;
    gl.useProgram(surf); gl.uniformMatrix4fv(gl.getUniformLocation(surf, "mvp"), false, M);
    gl.uniform3fv(gl.getUniformLocation(surf, "eye"), eye);
    attrib(surf, "pos", m.pos, 3, gl.FLOAT, false); attrib(surf, "nrm", m.nrm, 3, gl.FLOAT, false); attrib(surf, "rgba", m.rgba, 4, gl.FLOAT, false);
    gl.drawArrays(gl.TRIANGLES, 0, m.n);
  }
  function draw() {
    const dpr = window.devicePixelRatio || 1, w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h); const bg = D.background; gl.clearColor(bg[0], bg[1], bg[2], 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT); gl.enable(gl.DEPTH_TEST);
    const {M, eye} = matrix();
    gl.enable(gl.CULL_FACE); gl.cullFace(gl.BACK); drawMesh(walls, M, eye); gl.disable(gl.CULL_FACE);
    drawMesh(opaque, M, eye);
    gl.useProgram(pts); gl.uniformMatrix4fv(gl.getUniformLocation(pts, "mvp"), false, M);
    let drawn = 0;
    for (const L of layers) { if (!L.on || !L.n) continue;
      gl.uniform1f(gl.getUniformLocation(pts, "size"), (L.size || 1) * dpr);
      attrib(pts, "pos", L.pos, 3, gl.FLOAT, false); attrib(pts, "rgb", L.rgb, 3, gl.UNSIGNED_BYTE, true);
      gl.drawArrays(L.line ? gl.LINES : gl.POINTS, 0, L.n); if (!L.line) drawn += L.n; }
    // Glass last, blended over what it covers, without hiding it from the depth test.
    gl.enable(gl.BLEND); gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA); gl.depthMask(false);
    drawMesh(glass, M, eye); gl.depthMask(true); gl.disable(gl.BLEND);
    status.ready = "1"; status.drawn = String(drawn); status.yaw = (view.yaw * 180 / Math.PI).toFixed(1);
  }
  let drag = null;
  canvas.addEventListener("mousedown", e => { drag = [e.clientX, e.clientY]; canvas.style.cursor = "grabbing"; });
  window.addEventListener("mouseup", () => { drag = null; canvas.style.cursor = "grab"; });
  window.addEventListener("mousemove", e => { if (!drag) return;
    view.yaw -= (e.clientX - drag[0]) * 0.008; view.pitch += (e.clientY - drag[1]) * 0.008; drag = [e.clientX, e.clientY]; draw(); });
  canvas.addEventListener("wheel", e => { e.preventDefault(); view.dist *= Math.exp(e.deltaY * 0.001); draw(); }, {passive: false});
  canvas.addEventListener("dblclick", () => { view = Object.assign({}, home); draw(); });
  window.addEventListener("resize", draw);
  window.addEventListener("hashchange", () => { fromHash(); draw(); });
  fromHash();
  try { draw(); } catch (err) { fail(String(err)); }
})();
</script>
</body>
</html>
"""
