// Placeholder: import resolution (issue 12).
#pragma once
