"""The PRRR arm's URDF, installed as package data ``prrr_pin.urdf``
(:mod:`prrr_pin.app.shipped` reads it)."""
