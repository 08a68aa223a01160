# included by typo_in_included_file.prm
set Components = fluid
subsection Fluid
  set Viscossity = 0.01
end
