"""mpsflow: MPS simulation of stratified two-liquid flow between parallel plates."""
__version__ = "0.1.0"
