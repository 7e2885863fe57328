"""Kinematic trees on a fixed or floating base (Featherstone's parent array λ(i)): model, URDF
import, derivations, the ``tree`` kind, free-flyer integration and contacts.

``kinegen.robot("solo12")`` (or any URDF whose joints branch, ``floating_base=True`` for a free
flyer) gives a :class:`TreeRobot`; ``kinegen.load`` its kernels; ``kinegen.tree.contact_jacobian``
and ``kinegen.tree.constrained_forward_dynamics`` hold chosen tips on the ground."""
from .contacts import constrained_forward_dynamics, contact_jacobian
from .floating import difference, integrate, neutral, random_configuration
from .model import TreeFrame, TreeJoint, TreeRobot

__all__ = ["TreeFrame", "TreeJoint", "TreeRobot", "constrained_forward_dynamics", "contact_jacobian", "difference",
           "integrate", "neutral", "random_configuration"]
