"""``_Methods``: what a method of forming equations of motion gives (sympy's abstract base of
``KanesMethod`` and ``LagrangesMethod``)."""

from abc import ABC, abstractmethod


class _Methods(ABC):
    """An equations-of-motion method: coordinates, speeds, the mass matrix and forcing,
    their full forms, the solved right-hand side and linearization."""

    @property
    @abstractmethod
    def q(self):
        """The generalized coordinates."""

    @property
    @abstractmethod
    def u(self):
        """The generalized speeds."""

    @property
    @abstractmethod
    def mass_matrix(self):
        """The mass matrix of the dynamic equations."""

    @property
    @abstractmethod
    def forcing(self):
        """The forcing of the dynamic equations."""

    @property
    @abstractmethod
    def mass_matrix_full(self):
        """The mass matrix of the kinematic and dynamic equations together."""

    @property
    @abstractmethod
    def forcing_full(self):
        """The forcing of the kinematic and dynamic equations together."""

    @abstractmethod
    def rhs(self, inv_method=None):
        """The solved right-hand side ``[q'; u']``."""

    @abstractmethod
    def linearize(self, *args, **kwargs):
        """The linearized equations about an operating point."""
