/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | diffagg: diffusion-based aggregation for CFD-DEM
   \\    /   O peration     |
    \\  /    A nd           |
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    This file is part of diffagg, built on OpenFOAM (GPL-3.0-or-later).

\*---------------------------------------------------------------------------*/

#include "outputTransaction.H"
#include "OSspecific.H"
#include "OStringStream.H"
#include "Pstream.H"
#include "IOstreams.H"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

// * * * * * * * * * * * * * * * * Local Functions * * * * * * * * * * * * * //

namespace Foam
{

namespace
{

// Fault injection (DIFFAGG_FAULT="fail:N[:rank]" or "kill:N[:rank]")
struct faultPlan
{
    std::string kind;
    long step = 0;
    int rank = 0;
};

const faultPlan& plan()
{
    static const faultPlan p = []()
    {
        faultPlan f;
        const char* env = std::getenv("DIFFAGG_FAULT");
        if (env && *env)
        {
            std::string s(env);
            std::replace(s.begin(), s.end(), ':', ' ');
            std::istringstream is(s);
            is >> f.kind >> f.step;
            if (!(is >> f.rank))
            {
                f.rank = 0;
            }
            if ((f.kind != "fail" && f.kind != "kill") || f.step < 1)
            {
                FatalErrorInFunction
                    << "DIFFAGG_FAULT must be fail:N[:rank] or kill:N[:rank]"
                    << " (N >= 1), got '" << env << "'" << exit(FatalError);
            }
        }
        return f;
    }();
    return p;
}

long stepCount = 0;

// Count a step; false (errno ENOSPC) if it is the one to fail
bool step()
{
    ++stepCount;
    const faultPlan& p = plan();
    if (!p.kind.empty() && p.step == stepCount && p.rank == Pstream::myProcNo())
    {
        if (p.kind == "kill")
        {
            ::kill(::getpid(), SIGKILL);
        }
        errno = ENOSPC;
        return false;
    }
    return true;
}

std::string reason(const std::string& what, const std::string& path)
{
    return what + " " + path + ": " + std::strerror(errno);
}

// mkdir -p, no step counted (callers count theirs)
bool makeParents(const std::string& dir, std::string& why)
{
    if (dir.empty())
    {
        return true;
    }
    struct stat st;
    if (::stat(dir.c_str(), &st) == 0)
    {
        if (S_ISDIR(st.st_mode))
        {
            return true;
        }
        errno = ENOTDIR;
        why = reason("cannot make the folder", dir);
        return false;
    }
    const std::string::size_type slash = dir.rfind('/');
    if (slash != std::string::npos && slash > 0)
    {
        if (!makeParents(dir.substr(0, slash), why))
        {
            return false;
        }
    }
    if (::mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST)
    {
        why = reason("cannot make the folder", dir);
        return false;
    }
    return true;
}

std::string parentOf(const std::string& path)
{
    const std::string::size_type slash = path.rfind('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

// Write a file whole: every write(), fsync() and close() checked
bool writeWhole(const std::string& path, const std::string& bytes, std::string& why)
{
    if (!step())
    {
        why = reason("cannot write", path);
        return false;
    }
    if (!makeParents(parentOf(path), why))
    {
        return false;
    }
    const int fd = ::open(path.c_str(), O_WRONLY|O_CREAT|O_TRUNC|O_CLOEXEC, 0666);
    if (fd < 0)
    {
        why = reason("cannot write", path);
        return false;
    }
    std::size_t done = 0;
    while (done < bytes.size())
    {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0)
        {
            if (errno == EINTR)
            {
                continue;
            }
            why = reason("cannot write", path);
            ::close(fd);
            ::unlink(path.c_str());
            return false;
        }
        done += std::size_t(n);
    }
    if (::fsync(fd) != 0)
    {
        why = reason("cannot flush", path);
        ::close(fd);
        ::unlink(path.c_str());
        return false;
    }
    if (::close(fd) != 0)
    {
        why = reason("cannot close", path);
        ::unlink(path.c_str());
        return false;
    }
    return true;
}

bool renameTo(const std::string& from, const std::string& to, std::string& why)
{
    if (!step() || !makeParents(parentOf(to), why))
    {
        if (why.empty()) why = reason("cannot rename " + from + " to", to);
        return false;
    }
    if (::rename(from.c_str(), to.c_str()) != 0)
    {
        why = reason("cannot rename " + from + " to", to);
        return false;
    }
    return true;
}

bool removeFile(const std::string& path, std::string& why)
{
    if (!step() || (::unlink(path.c_str()) != 0 && errno != ENOENT))
    {
        why = reason("cannot remove", path);
        return false;
    }
    return true;
}

bool isFile(const std::string& path)
{
    struct stat st;
    return ::lstat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// Keep a copy of the file in place: a hard link, or a copy where links
// are not possible
bool keepOld(const std::string& file, const std::string& backup, std::string& why)
{
    if (!step() || !makeParents(parentOf(backup), why))
    {
        if (why.empty()) why = reason("cannot keep a copy of", file);
        return false;
    }
    ::unlink(backup.c_str());
    if (::link(file.c_str(), backup.c_str()) == 0)
    {
        return true;
    }
    std::ifstream is(file, std::ios::binary);
    std::ostringstream bytes;
    bytes << is.rdbuf();
    if (!is.good() && !is.eof())
    {
        why = reason("cannot read", file);
        return false;
    }
    --stepCount;    // the copy's write is the same step
    return writeWhole(backup, bytes.str(), why);
}

// A folder the process can write into (a read-only mount refuses root too)
bool writableFolder(const std::string& dir, std::string& why)
{
    if (!step() || !makeParents(dir, why))
    {
        if (why.empty()) why = reason("cannot make the folder", dir);
        return false;
    }
    if (::access(dir.c_str(), W_OK) != 0)
    {
        why = reason("cannot write into", dir);
        return false;
    }
    return true;
}

// The lines of COMMIT / ROLLBACK: "<flag> <path>", flag + (a file was in
// place and is kept in old/) or * (none was)
struct listedFile
{
    bool hadOld;
    std::string path;
};

std::vector<listedFile> readList(const std::string& file)
{
    std::vector<listedFile> list;
    std::ifstream is(file);
    std::string line;
    while (std::getline(is, line))
    {
        if (line.size() > 2 && (line[0] == '+' || line[0] == '*'))
        {
            list.push_back({line[0] == '+', line.substr(2)});
        }
    }
    return list;
}

const char* const newDir = "new";
const char* const oldDir = "old";
const char* const commitFile = "COMMIT";
const char* const rollbackFile = "ROLLBACK";

// Back to the old set: each file kept in old/ renamed into place, each
// file that had none and was published (it left new/) removed
bool rollBack
(
    const std::string& root,
    const std::string& stage,
    const std::vector<listedFile>& list,
    std::string& why
)
{
    for (const listedFile& e : list)
    {
        const std::string dst(root + "/" + e.path);
        const std::string old(stage + "/" + oldDir + "/" + e.path);
        const std::string staged(stage + "/" + newDir + "/" + e.path);
        if (e.hadOld)
        {
            if (isFile(old) && !renameTo(old, dst, why)) return false;
        }
        else if (!isFile(staged) && !removeFile(dst, why))
        {
            return false;
        }
    }
    return true;
}

// On to the new set: each staged file still in new/ renamed into place
bool rollForward
(
    const std::string& root,
    const std::string& stage,
    const std::vector<listedFile>& list,
    std::string& why
)
{
    for (const listedFile& e : list)
    {
        const std::string staged(stage + "/" + newDir + "/" + e.path);
        if (isFile(staged) && !renameTo(staged, root + "/" + e.path, why))
        {
            return false;
        }
    }
    return true;
}

bool removeStage(const std::string& stage, std::string& why)
{
    if (!step())
    {
        why = reason("cannot remove", stage);
        return false;
    }
    const fileName dir(stage);
    if (Foam::isDir(dir) && !Foam::rmDir(dir, true))
    {
        errno = EIO;
        why = reason("cannot remove", stage);
        return false;
    }
    return true;
}

fileName absolute(const fileName& f)
{
    return f.isAbsolute() ? f : fileName(cwd()/f);
}

} // End anonymous namespace

} // End namespace Foam


// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * * //

Foam::fileName Foam::outputTransaction::stagingFolder
(
    const fileName& root,
    const word& owner,
    const word& timeName
)
{
    return root/"postProcessing"/owner/(".transaction-" + timeName);
}


bool Foam::outputTransaction::writeFile
(
    const fileName& file,
    const std::string& bytes
)
{
    const std::string partial(absolute(file) + ".partial");
    std::string why;
    if
    (
        writeWhole(partial, bytes, why)
     && renameTo(partial, absolute(file), why)
    )
    {
        return true;
    }
    ::unlink(partial.c_str());
    WarningInFunction << why.c_str() << endl;
    return false;
}


void Foam::outputTransaction::reportSteps()
{
    if (!plan().kind.empty())
    {
        Pout<< "fault injection: " << stepCount << " steps" << endl;
    }
}


Foam::label Foam::outputTransaction::recover
(
    const Time& runTime,
    const word& owner
)
{
    label n = 0;
    string why;
    if (Pstream::master())
    {
        const fileName root(absolute(runTime.globalPath()));
        const fileName dir(root/"postProcessing"/owner);
        // (readDir skips hidden names)
        std::vector<std::string> entries;
        if (DIR* d = ::opendir(dir.c_str()))
        {
            while (const dirent* e = ::readdir(d))
            {
                const std::string name(e->d_name);
                if (name.compare(0, 13, ".transaction-") == 0)
                {
                    entries.push_back(name);
                }
            }
            ::closedir(d);
        }
        std::sort(entries.begin(), entries.end());
        for (const std::string& name : entries)
        {
            const std::string stage(dir + "/" + name);
            std::string err;
            bool ok = true;
            word done;
            if (isFile(stage + "/" + commitFile))
            {
                ok = rollForward
                (
                    root, stage, readList(stage + "/" + commitFile), err
                );
                done = "published the outputs of an interrupted run";
            }
            else if (isFile(stage + "/" + rollbackFile))
            {
                ok = rollBack
                (
                    root, stage, readList(stage + "/" + rollbackFile), err
                );
                done = "restored the outputs an interrupted run replaced";
            }
            else
            {
                done = "removed the unpublished outputs of an interrupted run";
            }
            ok = ok && removeStage(stage, err);
            if (!ok)
            {
                why = "Could not finish the outputs an interrupted run left in "
                    + stage + ": " + err;
                break;
            }
            Info<< "    " << done.c_str() << " (" << stage.c_str() << ")"
                << endl;
            ++n;
        }
    }
    Pstream::scatter(why);
    if (!why.empty())
    {
        FatalErrorInFunction << why.c_str() << exit(FatalError);
    }
    Pstream::scatter(n);
    return n;
}


// * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

Foam::fileName Foam::outputTransaction::relative(const fileName& file) const
{
    const fileName abs(absolute(file));
    const std::string prefix(root_ + "/");
    if (abs.compare(0, prefix.size(), prefix) != 0)
    {
        FatalErrorInFunction
            << "Output " << abs << " is outside the case " << root_
            << exit(FatalError);
    }
    return abs.substr(prefix.size());
}


bool Foam::outputTransaction::anyFailed(string& messages) const
{
    List<string> all(Pstream::nProcs());
    all[Pstream::myProcNo()] = error_;
    Pstream::gatherList(all);
    Pstream::scatterList(all);
    messages.clear();
    forAll(all, proci)
    {
        if (!all[proci].empty())
        {
            messages += "\n    ";
            if (Pstream::parRun())
            {
                messages += "rank " + Foam::name(proci) + ": ";
            }
            messages += all[proci];
        }
    }
    return !messages.empty();
}


void Foam::outputTransaction::abort
(
    const string& what,
    const string& fate,
    const string& messages
) const
{
    if (Pstream::master())
    {
        std::string why;
        removeStage(stage_, why);
    }
    // No rank stops (ending every rank) before the master has cleaned up
    returnReduce(true, andOp<bool>());
    FatalErrorInFunction
        << "Could not " << what.c_str() << " the outputs of time "
        << timeName_ << " (" << fate.c_str() << "):" << messages.c_str()
        << exit(FatalError);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::outputTransaction::outputTransaction
(
    const Time& runTime,
    const word& owner
)
:
    root_(absolute(runTime.globalPath())),
    timeName_(runTime.timeName()),
    stage_(stagingFolder(root_, owner, timeName_))
{
    string why;
    if (Pstream::master() && isDir(stage_))
    {
        if (isFile(stage_/commitFile) || isFile(stage_/rollbackFile))
        {
            why = "An interrupted run's outputs are unfinished in " + stage_;
        }
        else
        {
            std::string err;
            if (!removeStage(stage_, err)) why = err;
        }
    }
    Pstream::scatter(why);
    if (!why.empty())
    {
        FatalErrorInFunction << why.c_str() << exit(FatalError);
    }
}


// * * * * * * * * * * * * * * * * Destructor  * * * * * * * * * * * * * * * //

Foam::outputTransaction::~outputTransaction()
{
    // Not committed (an error elsewhere): the new files are not published
    for (const fileName& rel : files_)
    {
        ::unlink((stage_/newDir/rel).c_str());
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::outputTransaction::stage
(
    const fileName& file,
    const std::string& bytes
)
{
    const fileName rel(relative(file));
    if (!error_.empty())
    {
        return;
    }
    std::string why;
    if (writeWhole(stage_/newDir/rel, bytes, why))
    {
        files_.append(rel);
    }
    else
    {
        error_ = why;
    }
}


void Foam::outputTransaction::stage(const regIOobject& io)
{
    const Time& runTime = io.time();
    OStringStream os(runTime.writeFormat(), runTime.writeVersion());
    bool ok = io.writeHeader(os) && io.writeData(os);
    IOobject::writeEndDivider(os);
    if (!ok || !os.good())
    {
        if (error_.empty())
        {
            error_ = "cannot format " + io.objectPath();
        }
        return;
    }
    stage(io.objectPath(), os.str());
}


void Foam::outputTransaction::commit()
{
    string messages;

    // 1. Everything staged on every rank?
    if (anyFailed(messages))
    {
        abort("write", "earlier results are untouched", messages);
    }

    // 2. The destinations writable; the files in place kept in old/
    std::string lines;
    {
        std::string why;
        for (const fileName& rel : files_)
        {
            const fileName dst(root_/rel);
            const bool hadOld = isFile(dst);
            if
            (
                !writableFolder(dst.path(), why)
             || (hadOld && !keepOld(dst, stage_/oldDir/rel, why))
            )
            {
                error_ = why;
                break;
            }
            lines += (hadOld ? "+ " : "* ") + rel + "\n";
        }
    }
    if (anyFailed(messages))
    {
        abort("write", "earlier results are untouched", messages);
    }

    // 3. The commit point: the master writes the list of every rank's files
    List<string> all(Pstream::nProcs());
    all[Pstream::myProcNo()] = lines;
    Pstream::gatherList(all);
    if (Pstream::master())
    {
        std::string list;
        for (const string& s : all)
        {
            list += s;
        }
        const std::string partial(stage_/"COMMIT.partial");
        std::string why;
        if
        (
            !writeWhole(partial, list, why)
         || !renameTo(partial, stage_/commitFile, why)
        )
        {
            ::unlink(partial.c_str());
            error_ = why;
        }
    }
    if (anyFailed(messages))
    {
        abort("write", "earlier results are untouched", messages);
    }

    // 4. Publish: each rank renames its files into place
    {
        std::string why;
        for (const fileName& rel : files_)
        {
            if (!renameTo(stage_/newDir/rel, root_/rel, why))
            {
                error_ = why;
                break;
            }
        }
    }
    if (anyFailed(messages))
    {
        // Back to the old set on every rank
        std::string why;
        if (Pstream::master())
        {
            renameTo(stage_/commitFile, stage_/rollbackFile, why);
        }
        Pstream::scatter(messages);
        std::vector<listedFile> mine;
        for (const fileName& rel : files_)
        {
            mine.push_back({isFile(stage_/oldDir/rel), rel});
        }
        std::string rollWhy;
        error_ = rollBack(root_, stage_, mine, rollWhy) ? "" : rollWhy;
        string left;
        if (anyFailed(left))
        {
            FatalErrorInFunction
                << "Could not publish the outputs, nor restore the earlier"
                << " ones: the next run finishes the roll back from "
                << stage_ << messages.c_str() << left.c_str()
                << exit(FatalError);
        }
        files_.clear();
        abort("publish", "earlier results restored", messages);
    }
    files_.clear();

    // 5. Done: the staging folder goes (COMMIT first: what is left without
    //    it is the old set's copies)
    if (Pstream::master())
    {
        std::string why;
        if
        (
            !removeFile(stage_/commitFile, why)
         || !removeStage(stage_, why)
        )
        {
            error_ = why;
        }
    }
    if (anyFailed(messages))
    {
        FatalErrorInFunction
            << "The outputs are published, but the staging folder " << stage_
            << " could not be removed (the next run removes it)"
            << messages.c_str() << exit(FatalError);
    }
}


// ************************************************************************* //
