"""The shipped experiment files, installed as package data ``prrr_pin.configs``
(:mod:`prrr_pin.app.shipped` reads them)."""
