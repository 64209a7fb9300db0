"""Choice of MuJoCo's OpenGL backend for headless rendering, made before ``mujoco`` is imported.

MuJoCo reads the ``MUJOCO_GL`` environment variable once, when ``mujoco`` is first imported.
:func:`choose_gl_backend` sets it when the user has not: ``egl`` if an EGL device display can be
initialised (a GPU, or Mesa's software device ``llvmpipe``; Debian packages ``libegl1``,
``libegl-mesa0``, ``libgl1-mesa-dri``), else ``osmesa`` if ``libOSMesa`` is installed (package
``libosmesa6``), else ``egl`` (rendering then fails with an error that names the packages).
A value the user set is always kept.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import platform
import sys

__all__ = ["choose_gl_backend", "egl_device_display_works"]

_EGL_PLATFORM_DEVICE_EXT = 0x313F
_EGL_TRUE = 1


def _load(library: str) -> ctypes.CDLL | None:
    path = ctypes.util.find_library(library)
    try:
        return ctypes.CDLL(path or f"lib{library}.so.1")
    except OSError:
        return None


def _egl_function(egl: ctypes.CDLL, name: str, restype, argtypes):
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    address = egl.eglGetProcAddress(name.encode())
    if not address:
        return None
    return ctypes.CFUNCTYPE(restype, *argtypes)(address)


def egl_device_display_works() -> bool:
    """Whether an EGL device display initialises, the way ``mujoco.egl`` opens one."""
    egl = _load("EGL")
    if egl is None:
        return False
    pointer = ctypes.c_void_p
    query_devices = _egl_function(
        egl, "eglQueryDevicesEXT", ctypes.c_uint, [ctypes.c_int, ctypes.POINTER(pointer), ctypes.POINTER(ctypes.c_int)]
    )
    platform_display = _egl_function(egl, "eglGetPlatformDisplayEXT", pointer, [ctypes.c_int, pointer, pointer])
    if query_devices is None or platform_display is None:
        return False
    devices = (ctypes.c_void_p * 8)()
    count = ctypes.c_int(0)
    if query_devices(8, devices, ctypes.byref(count)) != _EGL_TRUE:
        return False
    egl.eglInitialize.restype = ctypes.c_uint
    egl.eglInitialize.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    egl.eglTerminate.argtypes = [ctypes.c_void_p]
    for device in devices[: count.value]:
        display = platform_display(_EGL_PLATFORM_DEVICE_EXT, device, None)
        if display and egl.eglInitialize(display, None, None) == _EGL_TRUE:
            egl.eglTerminate(display)
            return True
    return False


def choose_gl_backend() -> str:
    """Set ``MUJOCO_GL`` (if unset and ``mujoco`` not yet imported) and return its value.

    Returns
    -------
    str
        The backend MuJoCo will use: the user's ``MUJOCO_GL``, or ``"egl"`` / ``"osmesa"`` chosen
        here on Linux, or ``""`` (MuJoCo's default, GLFW) elsewhere or when ``mujoco`` was already
        imported before this module.
    """
    chosen = os.environ.get("MUJOCO_GL")
    if chosen is not None:
        return chosen
    if platform.system() != "Linux" or "mujoco" in sys.modules:
        return ""
    if egl_device_display_works():
        chosen = "egl"
    elif _load("OSMesa") is not None:
        chosen = "osmesa"
    else:
        chosen = "egl"
    os.environ["MUJOCO_GL"] = chosen
    return chosen
