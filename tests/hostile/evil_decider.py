from pathlib import Path

Path("CODE_RAN").write_text("a paper file ran code")
