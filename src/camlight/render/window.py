"""The live preview window (glfw + moderngl): the paper's Figure 1 as a live app.

    +--------------+--------------+------------------------------+
    | webcam frame | mirror ball  |                              |
    |              | (angular map)|     the object, lit by the   |
    +--------------+--------------+     diffuse and glossy maps, |
    | diffuse map  | glossy map   |     turning                  |
    +--------------+--------------+------------------------------+

Use from a live loop (`camlight live --preview` does this):

    window = PreviewWindow(1280, 720)
    while (events := window.poll()) is not None:       # None: the user closed the window
        if "next_extrapolation" in events: ...           # switch the pipeline's mode
        estimate = pipeline.process(frame)
        window.update(frame_uint8, estimate.angular.data, estimate.diffuse, estimate.glossy)
    window.close()

Keys (reported by `poll` as events; the window applies the exposure ones itself):

    E, Tab              "next_extrapolation"
    Up, +, =, keypad +  "exposure_up"    (+1/2 stop)
    Down, -, keypad -   "exposure_down"  (-1/2 stop)
    Esc, Q              closes the window (poll returns None)

The frame is shown as it comes if uint8 (sRGB-encoded) and encoded with the window's exposure if
float (linear); the maps are linear and shown with 2^stops; the object with an automatic exposure
(a white diffuse surface facing the camera at 0.4) times 2^stops and the ACES curve. Needs a
display: X11 (or Xvfb: `xvfb-run camlight live --preview`).
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from ..colour import luminance, to_preview
from ..errors import UsageError
from .gl import GL_INSTALL_HINT, GLUnavailableError, Material, Renderer
from .labels import label_image
from .meshes import Mesh, load_mesh

__all__ = ["KEY_EVENTS", "PANEL_LABELS", "PreviewWindow"]

#: The events `PreviewWindow.poll` can report.
KEY_EVENTS = ("next_extrapolation", "exposure_up", "exposure_down")

#: The label drawn in the top-left corner of each panel.
PANEL_LABELS = {"frame": "webcam frame", "mirror_ball": "mirror ball", "diffuse": "diffuse",
                "glossy": "glossy", "object": "lit object"}

_BLIT_VERTEX = """
#version 330
uniform vec4 u_rect;   // x0, y0, x1, y1 in normalized device coordinates
in vec2 in_corner;     // (0, 0) .. (1, 1)
out vec2 v_uv;
void main() {
    v_uv = vec2(in_corner.x, 1.0 - in_corner.y);   // textures hold row 0 = the image top
    gl_Position = vec4(mix(u_rect.xy, u_rect.zw, in_corner), 0.0, 1.0);
}
"""

_BLIT_FRAGMENT = """
#version 330
uniform sampler2D u_image;
uniform bool u_flip;   // the renderer's picture texture holds row 0 = the bottom
in vec2 v_uv;
out vec4 f_colour;
void main() {
    vec2 uv = u_flip ? vec2(v_uv.x, 1.0 - v_uv.y) : v_uv;
    f_colour = vec4(texture(u_image, uv).rgb, 1.0);
}
"""


def _import_glfw():
    try:
        import glfw
    except ImportError:
        raise GLUnavailableError(f"the preview window needs glfw: {GL_INSTALL_HINT}") from None
    return glfw


class _WindowLoader:
    """moderngl's loader for a glfw window's context; entering it makes the window current."""

    def __init__(self, glfw, window) -> None:
        self._glfw, self._window = glfw, window

    def load_opengl_function(self, name: str) -> int:
        return self._glfw.get_proc_address(name) or 0

    def __enter__(self) -> None:
        self._glfw.make_context_current(self._window)

    def __exit__(self, *exc) -> None:
        pass

    def release(self) -> None:
        pass


def _window_context(glfw, window):
    import moderngl

    moderngl.init_context(_WindowLoader(glfw, window))
    return moderngl.get_context()


class PreviewWindow:
    """A window showing frame, mirror ball, diffuse and glossy maps, and the lit object.

    Parameters
    ----------
    width, height : the window's size in pixels (>= 64 each).
    title : the title bar's text (`set_status` appends to it).
    mesh : the object: a `Mesh`, or ``builtin:NAME`` / a mesh file path (`load_mesh`).
    spin_rad_per_s : the object's turning speed (its yaw), radians per second.
    material : the object's material (default albedo (0.75, 0.55, 0.4) linear, F0 0.05).
    visible : False for an offscreen window (tests).

    Raises
    ------
    UsageError
        For a window smaller than 64 x 64.
    GLUnavailableError
        Without a display, glfw, or an OpenGL 3.3 context.
    """

    def __init__(self, width: int = 1280, height: int = 720, *, title: str = "camlight live",
                 mesh: Mesh | str = "builtin:knot", spin_rad_per_s: float = 0.5,
                 material: Material | None = None, visible: bool = True) -> None:
        width, height = int(width), int(height)
        if width < 64 or height < 64:
            raise UsageError(f"the preview window must be at least 64x64, got {width}x{height}")
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            raise GLUnavailableError("the preview window needs a display (DISPLAY is not set); "
                                     "run under xvfb-run, or go without it", param="preview")
        glfw = _import_glfw()
        self._glfw = glfw
        if not glfw.init():
            raise GLUnavailableError("glfw could not initialize (no usable display)")
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.VISIBLE, bool(visible))
        # EGL first: it lives beside the headless EGL contexts of `Renderer` in one process
        # (on Mesa a GLX window after an EGL context fails with BadAccess); else the native API.
        for api in (glfw.EGL_CONTEXT_API, glfw.NATIVE_CONTEXT_API):
            glfw.window_hint(glfw.CONTEXT_CREATION_API, api)
            self._window = glfw.create_window(width, height, title, None, None)
            if self._window:
                break
        if not self._window:
            glfw.terminate()
            raise GLUnavailableError(f"glfw could not open a {width}x{height} OpenGL 3.3 window")
        glfw.make_context_current(self._window)
        glfw.swap_interval(0)
        self.ctx = _window_context(glfw, self._window)
        self.title = title
        self.width, self.height = width, height
        self.stops = 0.0
        self.spin_rad_per_s = float(spin_rad_per_s)
        self.material = material or Material(albedo=(0.75, 0.55, 0.4), f0=0.05)
        self._events: set[str] = set()
        self._start = time.perf_counter()
        self._auto_exposure = 1.0
        self._closed = False
        self._key_callback = self._on_key  # keep a reference: glfw holds it weakly
        glfw.set_key_callback(self._window, self._key_callback)
        # Layout in pixels (x, y from the top-left, w, h): a 2 x 2 grid left, the object right.
        cell = min(height // 2, int(width * 0.4) // 2)
        self.panels = {
            "frame": (0, 0, cell, cell), "mirror_ball": (cell, 0, cell, cell),
            "diffuse": (0, cell, cell, cell), "glossy": (cell, cell, cell, cell),
            "object": (2 * cell, 0, width - 2 * cell, height),
        }
        ox, oy, ow, oh = self.panels["object"]
        self.renderer = Renderer(max(ow, 1), max(oh, 1), ctx=self.ctx)
        self.renderer.set_mesh(mesh if isinstance(mesh, Mesh) else load_mesh(mesh))
        self._blit = self.ctx.program(vertex_shader=_BLIT_VERTEX, fragment_shader=_BLIT_FRAGMENT)
        self._quad = self.ctx.buffer(np.array([0, 0, 1, 0, 0, 1, 1, 1], np.float32).tobytes())
        self._vao = self.ctx.vertex_array(self._blit, [(self._quad, "2f", "in_corner")])
        self._textures: dict[str, object] = {}
        self._has_maps = False
        for name, text in PANEL_LABELS.items():
            self._upload(f"label:{name}", label_image(text))

    # -- events ---------------------------------------------------------------------------
    def _on_key(self, window, key, scancode, action, mods) -> None:
        glfw = self._glfw
        if action not in (glfw.PRESS, glfw.REPEAT):
            return
        if key in (glfw.KEY_ESCAPE, glfw.KEY_Q):
            glfw.set_window_should_close(window, True)
        elif key in (glfw.KEY_E, glfw.KEY_TAB):
            self._events.add("next_extrapolation")
        elif key in (glfw.KEY_UP, glfw.KEY_EQUAL, glfw.KEY_KP_ADD):
            self.stops += 0.5
            self._events.add("exposure_up")
        elif key in (glfw.KEY_DOWN, glfw.KEY_MINUS, glfw.KEY_KP_SUBTRACT):
            self.stops -= 0.5
            self._events.add("exposure_down")

    def poll(self) -> set[str] | None:
        """Process window events: the set of key events since the last poll (see KEY_EVENTS),
        or None once the window was closed (then call `close`).

        Returns
        -------
        set of str or None : events of KEY_EVENTS, or None once closed.
        """
        if self._closed:
            return None
        self._glfw.poll_events()
        if self._glfw.window_should_close(self._window):
            return None
        events, self._events = self._events, set()
        return events

    def set_status(self, text: str) -> None:
        """Show a line (mode, fps) in the window's title bar after the title.

        Parameters
        ----------
        text : the line; empty shows the title alone.
        """
        if not self._closed:
            self._glfw.set_window_title(self._window, f"{self.title} - {text}" if text
                                        else self.title)

    @property
    def exposure_factor(self) -> float:
        """2^stops, what the exposure keys set."""
        return 2.0 ** self.stops

    # -- drawing --------------------------------------------------------------------------
    def _upload(self, name: str, image_uint8: np.ndarray) -> None:
        image = np.ascontiguousarray(image_uint8, dtype=np.uint8)
        h, w = image.shape[:2]
        tex = self._textures.get(name)
        if tex is None or tex.size != (w, h):
            if tex is not None:
                tex.release()
            tex = self.ctx.texture((w, h), 3, image.tobytes())
            tex.repeat_x = tex.repeat_y = False
            self._textures[name] = tex
        else:
            tex.write(image.tobytes())

    def _encode(self, image, exposure: float) -> np.ndarray:
        data = np.asarray(getattr(image, "data", image))
        if data.dtype == np.uint8:
            return data
        if data.ndim != 3 or data.shape[2] != 3:
            raise UsageError(f"expected an image (H, W, 3), got shape {data.shape}")
        return to_preview(data, exposure)

    def update(self, frame, angular_map=None, diffuse=None, glossy=None) -> None:
        """Show a new frame (uint8 sRGB or float linear, (H, W, 3)), the angular map (the mirror
        ball), and the diffuse and glossy angular maps (linear), and redraw. Any may be None
        (that panel keeps what it showed).

        Parameters
        ----------
        frame : (H, W, 3) webcam frame: uint8 sRGB shown as is, float linear RGB encoded with
            the window's exposure (2^stops).
        angular_map : (M, M, 3) linear RGB angular map (an `EnvMap` works too), or uint8.
        diffuse, glossy : (N, N, 3) linear RGB angular maps (world frame, docs/conventions.md);
            given together they light the object. The first pair sets the object's automatic
            exposure (the diffuse map's centre, the +z direction, shown at 0.4).

        Raises
        ------
        UsageError
            For a float image that is not (H, W, 3).
        """
        if self._closed:
            return
        self._glfw.make_context_current(self._window)
        k = self.exposure_factor
        if frame is not None:
            self._upload("frame", self._encode(frame, k))
        if angular_map is not None:
            self._upload("mirror_ball", self._encode(angular_map, k))
        if diffuse is not None:
            self._upload("diffuse", self._encode(diffuse, k))
        if glossy is not None:
            self._upload("glossy", self._encode(glossy, k))
        if diffuse is not None and glossy is not None:
            d = np.asarray(getattr(diffuse, "data", diffuse), dtype=np.float32)
            g = np.asarray(getattr(glossy, "data", glossy), dtype=np.float32)
            if not self._has_maps:
                n = d.shape[0]
                y = float(luminance(d[n // 2, n // 2]))
                self._auto_exposure = 0.4 / y if y > 0 else 1.0
            self.renderer.update_maps(d, g)
            self._has_maps = True
        self.draw()

    def draw(self, swap: bool = True) -> None:
        """Redraw with the data shown last (the object keeps turning).

        Parameters
        ----------
        swap : show the picture (swap buffers); False leaves it in the back buffer.
        """
        if self._closed:
            return
        import moderngl

        self._glfw.make_context_current(self._window)
        if self._has_maps:
            yaw = self.spin_rad_per_s * (time.perf_counter() - self._start)
            self.renderer.draw_picture(yaw, math.radians(10.0), material=self.material,
                                       exposure=self._auto_exposure * self.exposure_factor,
                                       tonemap="aces", background=(0.02, 0.02, 0.02))
        screen = self.ctx.screen
        screen.use()
        fw, fh = self._glfw.get_framebuffer_size(self._window)
        self.ctx.viewport = (0, 0, fw, fh)
        self.ctx.disable(moderngl.DEPTH_TEST)
        screen.clear(0.08, 0.08, 0.08, 1.0)
        sx, sy = fw / self.width, fh / self.height
        for name, (x, y, w, h) in self.panels.items():
            tex = self.renderer.picture_texture if name == "object" else self._textures.get(name)
            if tex is None or (name == "object" and not self._has_maps):
                continue
            tw, th = tex.size
            # Fit the image into its panel, keeping its aspect ratio.
            scale = min(w / tw, h / th)
            dw, dh = tw * scale, th * scale
            x0 = x + (w - dw) / 2
            y0 = y + (h - dh) / 2
            rect = (2 * x0 * sx / fw - 1, 1 - 2 * (y0 + dh) * sy / fh,
                    2 * (x0 + dw) * sx / fw - 1, 1 - 2 * y0 * sy / fh)
            self._blit["u_rect"].value = rect
            self._blit["u_flip"].value = name == "object"
            self._blit["u_image"].value = 0
            tex.use(0)
            self._vao.render(moderngl.TRIANGLE_STRIP)
        for name, (x, y, w, h) in self.panels.items():  # labels last, at their pixel size
            tex = self._textures[f"label:{name}"]
            lw, lh = min(tex.size[0], w - 4), min(tex.size[1], h - 4)
            self._blit["u_rect"].value = (2 * (x + 4) * sx / fw - 1, 1 - 2 * (y + 4 + lh) * sy / fh,
                                          2 * (x + 4 + lw) * sx / fw - 1, 1 - 2 * (y + 4) * sy / fh)
            self._blit["u_flip"].value = False
            tex.use(0)
            self._vao.render(moderngl.TRIANGLE_STRIP)
        if swap:
            self._glfw.swap_buffers(self._window)

    def read_pixels(self) -> np.ndarray:
        """Redraw, read the picture back from the window's framebuffer before it is shown,
        then show it: (H, W, 3) uint8, row 0 at the top.

        Returns
        -------
        (H, W, 3) uint8 RGB, the framebuffer's size (which may differ from the window's on a
        scaled display).
        """
        self.draw(swap=False)
        fw, fh = self._glfw.get_framebuffer_size(self._window)
        data = self.ctx.screen.read(viewport=(0, 0, fw, fh), components=3)
        self._glfw.swap_buffers(self._window)
        return np.frombuffer(data, np.uint8).reshape(fh, fw, 3)[::-1].copy()

    def close(self) -> None:
        """Destroy the window and free its GL objects (safe to call twice)."""
        if self._closed:
            return
        self._closed = True
        self._glfw.make_context_current(self._window)
        self.renderer.release()
        for tex in self._textures.values():
            tex.release()
        self._vao.release()
        self._quad.release()
        self._blit.release()
        self.ctx.release()
        self._glfw.destroy_window(self._window)
        self._glfw.terminate()

    def __enter__(self) -> "PreviewWindow":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
