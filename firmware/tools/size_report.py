"""Flash and RAM use of the firmware image, from arm-none-eabi-size (Berkeley format).

flash = text + data (initialised data is stored in flash and copied to RAM at reset);
ram = data + bss (bss includes the stack and heap reserved by the linker script).
"""

import subprocess
import sys

FLASH_BYTES = 1024 * 1024
RAM_BYTES = 128 * 1024  # SRAM1 + SRAM2; the 64 KiB CCM is not used

elf, size_tool = sys.argv[1], sys.argv[2]
out = subprocess.run([size_tool, elf], check=True, capture_output=True, text=True).stdout
text, data, bss = (int(x) for x in out.splitlines()[1].split()[:3])
flash, ram = text + data, data + bss
print(f"flash {flash} B ({100 * flash / FLASH_BYTES:.1f} % of 1 MiB), "
      f"RAM {ram} B ({100 * ram / RAM_BYTES:.1f} % of 128 KiB, stack included)")
