"""The robot kinds kinegen ships, registered with :mod:`kinegen.kind` (one line per kind).

Adding a kind: write a package with its model, derivations, header, runtime class and a
``Kind``, then add one line here (or call ``kinegen.kind.register`` from your own code)."""
from .planar.kind import KIND as PLANAR_PARALLEL
from .kind import register
from .serial import KIND as SERIAL
from .stewart.kind import KIND as GOUGH_STEWART
from .tree.kind import KIND as TREE

register(SERIAL)
register(GOUGH_STEWART)
register(PLANAR_PARALLEL)
register(TREE)
