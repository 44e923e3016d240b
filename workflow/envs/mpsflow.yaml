# Software of every rule (used with --software-deployment-method conda; the README's
# main command uses the project's virtual environment instead).
channels:
  - conda-forge
dependencies:
  - python>=3.10
  - numpy
  - scipy
  - numba
  - xarray
  - netcdf4
  - pyyaml
  - matplotlib
  - pip
  - pip:
      - -e ../..
