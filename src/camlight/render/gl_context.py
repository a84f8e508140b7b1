"""OpenGL contexts for the GPU renderer: a headless one through EGL (`create_context`), the
error and install hint where none can be made, and making a context current."""

from __future__ import annotations

from ..errors import CamlightError

__all__ = ["GLUnavailableError", "GL_INSTALL_HINT", "create_context"]


#: What to install when no OpenGL context can be created (Debian / Ubuntu).
GL_INSTALL_HINT = ("pip install 'camlight[gl]' and, for headless EGL on Mesa's llvmpipe, "
                   "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1")


class GLUnavailableError(CamlightError):
    """No OpenGL 3.3 context could be created (no moderngl, or no EGL / display driver)."""

    exit_code = 1


def create_context(backend: str | None = "egl"):
    """A standalone (headless) moderngl context, OpenGL >= 3.3, through EGL by default.

    Parameters
    ----------
    backend : str or None, moderngl's context backend ("egl": headless; None: the platform's
        default).

    Returns
    -------
    moderngl.Context : a standalone context, OpenGL 3.3 core or later.

    Raises
    ------
    GLUnavailableError
        Where moderngl is missing or no context can be created; the message says what to
        install.
    """
    try:
        import moderngl
    except ImportError:
        raise GLUnavailableError(f"GPU rendering needs moderngl: {GL_INSTALL_HINT}") from None
    try:
        kwargs = {"backend": backend} if backend else {}
        return moderngl.create_standalone_context(require=330, **kwargs)
    except Exception as exc:  # moderngl raises plain Exception when EGL or the driver is missing
        raise GLUnavailableError(
            f"no OpenGL 3.3 context ({backend or 'default'} backend: {exc}); {GL_INSTALL_HINT}"
        ) from None


def _make_current(ctx) -> None:
    """Make `ctx` the thread's current context (a process may hold several: headless ones and a
    window's). It stays current afterwards, as a new moderngl context does: leaving a `with ctx`
    block would leave no context current at all (glcontext's EGL backend)."""
    ctx.__enter__()
