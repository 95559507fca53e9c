"""The PRRR arm's URDF, installed as package data ``prrr_pin.urdf``
(:mod:`prrr_pin.shipped` reads it)."""
