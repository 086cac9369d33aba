"""vffs-mj: dynamics of vibrating flip-flow screens with a MuJoCo model and analytic solutions."""

__version__ = "0.1.0"

__all__ = ["__version__"]
