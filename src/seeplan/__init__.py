"""seeplan: look only where the plan needs it.

Integration of 3D object recognition and task planning for tabletop
manipulation (after Duff, Erdem & Patoglu 2013).
"""

__version__ = "0.1.0"
