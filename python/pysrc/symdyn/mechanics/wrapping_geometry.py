"""Wrapping geometry for pathways (``WrappingSphere``, ``WrappingCylinder``)."""

from .._unbuilt import unbuilt_class

_M = "symdyn.mechanics.wrapping_geometry"
WrappingGeometryBase = unbuilt_class("WrappingGeometryBase", _M)
WrappingSphere = unbuilt_class("WrappingSphere", _M, WrappingGeometryBase)
WrappingCylinder = unbuilt_class("WrappingCylinder", _M, WrappingGeometryBase)
