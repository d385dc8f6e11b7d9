"""Studies behind the paper's figures and tables; the notebooks call these."""
